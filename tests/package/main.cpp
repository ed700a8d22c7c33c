#include <cstdio>
#include <orrery/core/engine.h>
#include <orrery/render/scene.h>
// A minimal host: one engine, a planet (atmosphere, no terrain), a camera, one frame.
int main() {
  orrery::Engine e;
  orrery::scene::create_planet(e, "mars", {true, false});
  orrery::scene::create_camera(e, {0, 0, 1e7, 0, -90, 40});
  auto& s = e.update(0);
  std::printf("tables recomputed: %zu\n", s.tables_recomputed.size());
}
