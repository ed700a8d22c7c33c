#pragma once
// The renderer: reads the engine's state (active planet, camera, sun, atmosphere tables,
// terrain mesh) and draws it with GL 4.5 into an offscreen HDR target; tone maps; reads
// back linear floats or 8-bit sRGB. The host owns the context and the loop: it calls
// engine.update(dt), then renderer.draw(width, height). GL state is restored afterwards.
#include <map>
#include <memory>
#include <optional>

#include <glm/vec3.hpp>
#include <string>

#include "orrery/atmosphere/evaluator.h"
#include "orrery/atmosphere/tables.h"
#include "orrery/core/engine.h"
#include "orrery/core/image.h"

namespace orrery::render {

class GlContext;

struct PassTimings {
  std::map<std::string, double> cpu_ms;  // per pass, CPU side (glFinish-bounded when timing)
  double total_ms = 0.0;
};

// How the atmosphere is evaluated. `tables` is the paper's method (precomputed tables,
// per-fragment lookups, Eq. 8); the ray marchers integrate Eq. 5 directly, per fragment
// or per vertex (O'Neil 2005), as the baseline of the paper's Table 2. `none` draws the
// planet lit by unattenuated sunlight (the paper's "terrain only" timings of Table 1).
enum class AtmosphereMethod { tables, raymarch_fragment, raymarch_vertex, none };
// sphere: the paper's front-face-culled shell; automatic: the faster of the two at equal
// output (BENCHMARKS.md): the shell from outside the atmosphere, where it covers only the
// atmosphere's disc, a full-screen triangle from inside.
enum class SkyGeometry { automatic, fullscreen, sphere };

struct RendererOptions {
  bool measure_passes = false;  // glFinish after each pass so CPU timings are per pass
  AtmosphereMethod method = AtmosphereMethod::tables;
  SkyGeometry sky_geometry = SkyGeometry::automatic;
  int view_samples = 32;        // ray marchers only
  int light_samples = 8;
  int planet_rings = 128;       // tessellated sphere (until terrain, or far away)
  int planet_segments = 256;
  int sky_rings = 128;          // sky sphere (SkyGeometry::sphere or raymarch_vertex)
  int sky_segments = 128;
  bool force_sphere = false;    // ignore the terrain mesh (tests, Table 2)
  glm::vec3 background{0.0f};   // radiance of empty space (tests use magenta to find holes)
  // Eq. 8 form for the tables method; unset = the scene's SceneSettings::eq8.
  std::optional<atmosphere::Eq8Form> eq8;
};

const char* to_string(AtmosphereMethod m);

class Renderer {
 public:
  // ctx must be current on this thread for the renderer's whole life.
  Renderer(Engine& engine, GlContext& ctx, RendererOptions options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the active camera's view into the HDR target (width x height) and tone maps.
  // Adds the passes drawn (and why), draw calls and triangles to engine.last_stats().
  void draw(int width, int height);

  ImageF read_hdr() const;      // linear radiance (before exposure), RGBA float
  ImageF read_display() const;  // after exposure and tone map, linear [0,1]
  Image8 read_srgb8() const;    // 8-bit sRGB
  // Reversed-Z depth (1 at the near plane, 0 at infinity), rows top to bottom, in R.
  ImageF read_depth() const;
  // Copies the tone-mapped image to the context's default framebuffer (windows).
  void present(int framebuffer_width, int framebuffer_height);

  // Tables to draw the active planet with, instead of the atmosphere system's (tests and
  // benchmarks that compare one table set against the reference). nullptr restores.
  void set_tables_override(std::shared_ptr<const atmosphere::TableSet> tables);

  const PassTimings& timings() const;
  // The white point of the last frame's tone map (the sun's colour, mean 1).
  glm::vec3 white_point() const;
  std::uint64_t backend_draw_calls() const;  // the backend's own count, for tests

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience for batch use: headless context + renderer + one frame -> PNG.
void render_to_png(Engine& engine, int width, int height, const std::string& path);

}  // namespace orrery::render
