// Terrain LOD benchmark (issue 5): a fixed camera path (outside the atmosphere, entering
// it, near the ground in the Alps, near a pole); LOD selection + culling ms per frame,
// mesh extraction ms, triangles, measured maximum screen-space error. One core.
//   bench_terrain_lod [earth|mars] [frames_per_segment] [pixel_error]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "orrery/core/data_path.h"
#include "orrery/core/geo.h"
#include "orrery/terrain/planet_terrain.h"
#include "orrery/terrain/terrain_lod.h"

using namespace orrery;
using namespace orrery::terrain;

struct Key {
  const char* name;
  double lat, lon, alt_m, heading, pitch;
};

int main(int argc, char** argv) {
  std::string planet = argc > 1 ? argv[1] : "earth";
  int frames = argc > 2 ? std::max(2, std::atoi(argv[2])) : 60;
  double tau = argc > 3 ? std::atof(argv[3]) : 1.0;
  DataPath dp;
  TerrainSources src;
  src.planet = planet;
  src.require_data = true;
  TileLayout layout;
  layout.grid_log2 = planet == "mars" ? 6 : 8;  // the paper: 65^2 (Mars), 257^2 (Earth)
  auto t0 = std::chrono::steady_clock::now();
  PlanetTerrain pt = load_planet_terrain(src, {layout.tiles_x, layout.tiles_y}, dp);
  LodSettings lod;
  lod.pixel_error = tau;
  TerrainLod tree(pt.height, pt.albedo, layout, lod);
  tree.build_all_tiles(1);
  double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("planet %s, elevation: %s\nalbedo: %s\ntiles %dx%d of %d^2, levels %d, tau %.2f px, "
              "1920x1080, fov 60; load+build %.2f s (1 thread)\n",
              planet.c_str(), pt.elevation_source.c_str(), pt.albedo_source.c_str(), layout.tiles_x,
              layout.tiles_y, (1 << layout.grid_log2) + 1, tree.levels(), tau, build_s);
  // Path: keyframes interpolated in lat/lon and log-altitude. Altitudes above the ground.
  std::vector<Key> keys = planet == "mars"
      ? std::vector<Key>{{"outside", 18, -134, 8e6, 0, -90}, {"entering", 18, -134, 80e3, 0, -30},
                         {"ground (Olympus Mons)", 18.4, -133.9, 300, 90, -5}, {"pole", 89.5, 0, 3000, 180, -10}}
      : std::vector<Key>{{"outside", 46, 8, 2e7, 0, -90}, {"entering", 46, 8, 100e3, 0, -30},
                         {"ground (Alps)", 46.55, 7.98, 300, 150, -5}, {"pole", 89.5, 0, 3000, 180, -10}};
  TerrainMesh mesh;
  std::printf("\nCPU = this thread's CPU time (one core); wall includes time lost to other processes.\n");
  std::printf("| segment | frames | LOD+cull CPU ms mean / max | LOD+cull wall ms mean | mesh CPU ms mean | "
              "LOD+cull+mesh CPU ms | triangles mean / max | patches | max error px |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t s = 0; s < keys.size(); ++s) {
    const Key& a = keys[s];
    const Key& b = keys[std::min(s + 1, keys.size() - 1)];
    double sel = 0, sel_max = 0, wall = 0, msh = 0, tri = 0, tri_max = 0, err = 0, patches = 0;
    for (int f = 0; f < frames; ++f) {
      double t = s + 1 < keys.size() ? static_cast<double>(f) / frames : 0.0;
      double lat = a.lat + t * (b.lat - a.lat), lon = a.lon + t * (b.lon - a.lon);
      double alt = std::exp(std::log(a.alt_m) + t * (std::log(b.alt_m) - std::log(a.alt_m)));
      double heading = a.heading + t * (b.heading - a.heading), pitch = a.pitch + t * (b.pitch - a.pitch);
      double ground = std::max(0.0, pt.height->display_m(pt.height->height_m(lat, lon, 40)));
      glm::dvec3 pos = geo::position_from_lat_lon_alt(geo::deg_to_rad(lat), geo::deg_to_rad(lon), ground + alt, pt.radius_m);
      glm::dvec3 fwd = geo::direction_from_heading_pitch(pos, geo::deg_to_rad(heading), geo::deg_to_rad(pitch));
      LodCamera cam;
      cam.position_m = pos;
      cam.orientation = geo::look_rotation(fwd, glm::normalize(pos));
      const LodStats& st = tree.update(cam, mesh);
      sel += st.select_cpu_ms;
      sel_max = std::max(sel_max, st.select_cpu_ms);
      wall += st.select_ms;
      msh += st.mesh_cpu_ms;
      tri += static_cast<double>(st.triangles);
      tri_max = std::max(tri_max, static_cast<double>(st.triangles));
      patches += static_cast<double>(st.patches);
      err = std::max(err, st.max_pixel_error);
      if (std::getenv("BENCH_VERBOSE"))
        std::printf("  frame %d: visited %lld refined %lld forced %lld leaves %lld culled %lld tiles %lld/%lld "
                    "new verts %lld sel %.3f mesh %.3f\n", f, (long long)st.nodes_visited, (long long)st.nodes_refined,
                    (long long)st.nodes_forced, (long long)st.leaves, (long long)st.nodes_frustum_culled,
                    (long long)st.tiles_visible, (long long)st.tiles_culled, (long long)st.vertices_computed,
                    st.select_cpu_ms, st.mesh_cpu_ms);
    }
    std::printf("| %s | %d | %.3f / %.3f | %.3f | %.3f | %.3f | %.0f / %.0f | %.0f | %.3f |\n", a.name, frames,
                sel / frames, sel_max, wall / frames, msh / frames, (sel + msh) / frames, tri / frames, tri_max,
                patches / frames, err);
  }
  return 0;
}
