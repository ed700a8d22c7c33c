#include "orrery/render/paper_scenes.h"

namespace orrery::scene {

const std::vector<SceneDescription>& paper_scenes() {
  // Paper Fig. 4: Earth from space; South America after sunrise; the Alps (46.5 N, 9 E)
  // at sunrise, early morning and midday; Mars from space; Valles Marineris (10 S, 70 W).
  static const std::vector<SceneDescription> scenes = {
      {"earth_space", "Earth from space", "earth", {20, 10, 2.0e7, 180, -90, 40}, 40, 120, 4},
      {"south_america_sunrise", "South America after sunrise", "earth", {-15, -60, 1.5e6, 270, -55, 50}, 80, 90, 10},
      {"alps_sunrise", "The Alps at sunrise", "earth", {46.5, 9, 4000, 90, 3, 60}, 89.5, 95, 10},
      {"alps_morning", "The Alps in the early morning", "earth", {46.5, 9, 4000, 90, 3, 60}, 75, 110, 10},
      {"alps_midday", "The Alps at midday", "earth", {46.5, 9, 4000, 0, 3, 60}, 30, 180, 10},
      {"mars_space", "Mars from space", "mars", {10, -60, 1.2e7, 180, -90, 40}, 40, 120, 10},
      {"valles_marineris", "Valles Marineris", "mars", {-10, -70, 30000, 0, -10, 60}, 60, 120, 20},
  };
  return scenes;
}

const SceneDescription* find_paper_scene(const std::string& name) {
  for (const auto& s : paper_scenes())
    if (s.name == name) return &s;
  return nullptr;
}

void build_scene(Engine& engine, const SceneDescription& s) {
  create_planet(engine, s.planet);
  create_camera(engine, s.camera);
  set_sun_zenith_azimuth(engine, s.sun_zenith_deg, s.sun_azimuth_deg);
  engine.patch_settings([&](SceneSettings& st) { st.exposure = s.exposure; });
}

}  // namespace orrery::scene
