// terrain_preview: rasterises the LOD mesh on the CPU (no GL) to a PNG, to look at it, and
// prints the smallest triangle angle near the poles. PREVIEW_NO_CAPS=1: the lat/lon pole
// rows instead of the polar caps; PREVIEW_NO_CULL=1: no culling; PREVIEW_FOV: fov (deg).
//   terrain_preview earth|mars LAT LON ALT_M HEADING PITCH OUT.png [W H] [wire]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <glm/geometric.hpp>

#include "../bench_help.h"
#include "../../tests/terrain/soft_raster.h"
#include "orrery/core/data_path.h"
#include "orrery/core/geo.h"
#include "orrery/core/image.h"
#include "orrery/terrain/planet_terrain.h"

using namespace orrery;
using namespace orrery::terrain;

static int run(int argc, char** argv);

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // bad data file, camera or size: say what, exit 1
    std::fprintf(stderr, "terrain_preview: %s\n", e.what());
    return 1;
  }
}

static int run(int argc, char** argv) {
  orrery::bench::exit_if_help(argc, argv, "usage: terrain_preview earth|mars LAT LON ALT_M HEADING PITCH OUT.png [W H] [wire]");
  if (argc < 8) {
    std::fprintf(stderr, "usage: terrain_preview earth|mars LAT LON ALT_M HEADING PITCH OUT.png [W H] [wire]\n");
    return 2;
  }
  std::string planet = argv[1];
  double lat = std::atof(argv[2]), lon = std::atof(argv[3]), alt = std::atof(argv[4]);
  double heading = std::atof(argv[5]), pitch = std::atof(argv[6]);
  int w = argc > 9 ? std::atoi(argv[8]) : 960, h = argc > 9 ? std::atoi(argv[9]) : 540;
  DataPath dp;
  TerrainSources src;
  src.planet = planet;
  TileLayout layout;
  layout.grid_log2 = planet == "mars" ? 6 : 8;
  if (std::getenv("PREVIEW_NO_CAPS")) layout.polar_caps = false;  // the lat/lon pole rows
  PlanetTerrain pt = load_planet_terrain(src, {layout.tiles_x, layout.tiles_y}, dp);
  LodSettings lod;
  if (std::getenv("PREVIEW_NO_CULL")) lod.frustum_culling = lod.horizon_culling = false;
  TerrainLod tree(pt.height, pt.albedo, layout, lod);
  double g = std::max(0.0, pt.height->display_m(pt.height->height_m(lat, lon, 40)));
  LodCamera cam;
  cam.position_m = geo::position_from_lat_lon_alt(geo::deg_to_rad(lat), geo::deg_to_rad(lon), g + alt, pt.radius_m);
  cam.orientation = geo::look_rotation(
      geo::direction_from_heading_pitch(cam.position_m, geo::deg_to_rad(heading), geo::deg_to_rad(pitch)),
      glm::normalize(cam.position_m));
  if (const char* fov = std::getenv("PREVIEW_FOV")) cam.fov_y_deg = std::atof(fov);  // default 60
  cam.viewport_width_px = w;
  cam.viewport_height_px = h;
  TerrainMesh mesh;
  const LodStats& st = tree.update(cam, mesh);
  glm::dvec3 sun = geo::direction_from_zenith_azimuth(cam.position_m, geo::deg_to_rad(60), geo::deg_to_rad(135));
  const bool wire = argc > 10 && std::string(argv[10]) == "wire";
  auto img = testing::rasterise(mesh, cam, w, h, sun, wire);
  ImageF f;
  f.width = w;
  f.height = h;
  f.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  for (int i = 0; i < w * h; ++i) {
    for (int c = 0; c < 3; ++c) f.rgba[4 * i + c] = std::min(1.0f, img.rgb[3 * i + c] * 1.6f);
    f.rgba[4 * i + 3] = 1;
  }
  write_png(argv[7], to_srgb8(f));
  // Triangle shape near the poles: the smallest angle of any triangle poleward of 85 deg.
  double min_angle = 180;
  for (const auto& p : mesh.patches)
    for (std::uint32_t t = 0; t < p.index_count; t += 3) {
      glm::dvec3 w[3];
      for (int k = 0; k < 3; ++k)
        w[k] = p.origin_m + glm::dvec3(mesh.vertices[p.first_vertex + mesh.indices[p.first_index + t + k]].position);
      if (std::abs(w[0].z) / glm::length(w[0]) <= std::sin(85.0 * 3.14159265358979 / 180)) continue;
      for (int k = 0; k < 3; ++k) {
        glm::dvec3 a = glm::normalize(w[(k + 1) % 3] - w[k]), b = glm::normalize(w[(k + 2) % 3] - w[k]);
        min_angle = std::min(min_angle, std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) * 180 / 3.14159265358979);
      }
    }
  if (min_angle < 180) std::printf("smallest triangle angle poleward of 85 deg: %.2f deg\n", min_angle);
  std::printf("%s: %lld triangles, %lld patches, select %.2f ms, mesh %.2f ms, max error %.2f px; %s\n", argv[7],
              (long long)st.triangles, (long long)st.patches, st.select_ms, st.mesh_ms, st.max_pixel_error,
              pt.elevation_source.c_str());
  return 0;
}
