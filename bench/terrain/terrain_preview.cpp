// terrain_preview: rasterises the LOD mesh on the CPU (no GL) to a PNG, to look at it.
//   terrain_preview earth|mars LAT LON ALT_M HEADING PITCH OUT.png [W H] [wire]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "../../tests/terrain/soft_raster.h"
#include "orrery/core/data_path.h"
#include "orrery/core/geo.h"
#include "orrery/core/image.h"
#include "orrery/terrain/planet_terrain.h"

using namespace orrery;
using namespace orrery::terrain;

int main(int argc, char** argv) {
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
  std::printf("%s: %lld triangles, %lld patches, select %.2f ms, mesh %.2f ms, max error %.2f px; %s\n", argv[7],
              (long long)st.triangles, (long long)st.patches, st.select_ms, st.mesh_ms, st.max_pixel_error,
              pt.elevation_source.c_str());
  return 0;
}
