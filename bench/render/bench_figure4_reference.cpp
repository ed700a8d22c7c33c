// Image quality of every Figure 4 scene against the exact single-scattering reference, per
// pixel (issue 13): each scene is drawn with the smooth sphere of the ground albedo (the
// reference knows the sphere, not the terrain) and single scattering, read back as linear
// HDR, and every pixel is compared with atmosphere::ReferenceIntegrator along the same ray:
// sky pixels the whole ray, planet pixels the segment to the surface point the depth gives
// (on the sphere) plus the ground's reflection of the attenuated sun.
// Usage: bench_figure4_reference [--width W --height H] [--out DIR] [--scene NAME]
// [--aerial-width N --aerial-height N --aerial-slices N --aerial-steps N] (the volume's
// [--band-pixels N --band-slices N --band-span-1e4 N] (from space the terminator band's volume:
// a column every N pixels; its slices; the sun cosines' span over a cell that a pixel still
// blends, in 1e-4; "band update ms", its redraw)
// [--alt-km N --pitch-down-deg N --fov-deg N --sun-zenith-deg N] (a scene's pose changed: its
// camera that high, looking that far down, with that field of view, the sun that far from
// the zenith; with --scene, e.g.
// the two layouts of the volume from space either side of their switch) (the volume's
// knobs: its accuracy here against its update's time, the "volume update ms" column, the
// median of 5 updates, each forced by lowering the sun a hundredth of a degree: from space
// the volume depends on the sun's elevation alone; the "sky view update ms" column, the
// sky-view table's time in the same frames, where it was redrawn: inside the atmosphere, and
// from space where the limb band is wider than --space-band-mdeg milli-degrees, default 100,
// LutSpec::space_sky_view_band_deg; 100000 marches every ring); prints a Markdown table (median and
// 99th-percentile relative error, sky and ground, per method) and writes
// DIR/figure4_reference.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "bench_args.h"
#include "orrery/atmosphere/atmosphere_system.h"
#include "orrery/atmosphere/reference.h"
#include "orrery/core/components.h"
#include "orrery/core/engine.h"
#include "orrery/core/geo.h"
#include "orrery/render/camera_math.h"
#include "orrery/render/context.h"
#include "orrery/render/renderer.h"
#include "orrery/scene/paper_scenes.h"
#include "orrery/scene/scene.h"

using namespace orrery;

namespace {

struct Errors {
  std::vector<double> sky, ground;
  double band_update_ms = -1.0;  // the terminator band's volume (from space, where drawn)
  double volume_update_ms = -1.0;  // the aerial-perspective volume's update (median), lut with the volume
  double sky_view_update_ms = -1.0;  // the sky-view table's (median), where the frame draws one
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// The lut knobs from the options (the volume's size and steps, the sky's march from space,
// and the other marches: from space the march variant's).
atmosphere::LutSpec lut_spec(const bench::BenchArgs& args) {
  atmosphere::LutSpec spec;
  spec.aerial_width = args.extra.at("aerial-width");
  spec.aerial_height = args.extra.at("aerial-height");
  spec.aerial_slices = args.extra.at("aerial-slices");
  spec.aerial_steps = args.extra.at("aerial-steps");
  spec.space_steps = args.extra.at("space-steps");
  spec.steps = args.extra.at("steps");
  spec.space_sky_view_band_deg = 1e-3 * args.extra.at("space-band-mdeg");
  spec.aerial_band_pixels = args.extra.at("band-pixels");
  spec.aerial_band_slices = args.extra.at("band-slices");
  spec.aerial_band_cell_span = 1e-4 * args.extra.at("band-span-1e4");
  return spec;
}

Errors measure(render::GlContext& ctx, const scene::SceneDescription& s, render::AtmosphereMethod method, bool volume,
               int w, int h, const bench::BenchArgs& args) {
  Engine engine;
  scene::build_scene(engine, s);
  engine.patch_settings([](SceneSettings& st) { st.multiple_scattering = false; });
  scene::set_viewport(engine, w, h);
  engine.update(0);
  render::RendererOptions opt;
  opt.method = method;
  opt.force_sphere = true;
  opt.multiple_scattering = false;
  opt.lut_aerial_volume = volume;
  opt.lut = lut_spec(args);
  opt.measure_passes = true;  // glFinish after each pass: per-pass times
  render::Renderer r(engine, ctx, opt);
  r.draw(w, h);
  ImageF img = r.read_hdr(), depth = r.read_depth();
  Errors out;
  const Registry& reg = engine.registry();
  Entity cam = scene::active_camera(engine), planet = scene::active_planet(engine);
  const auto& params = reg.get<atmosphere::AtmosphereComponent>(planet).params;
  atmosphere::ReferenceIntegrator ref(params);
  const Transform& tf = reg.get<Transform>(cam);
  const Camera& cc = reg.get<Camera>(cam);
  const glm::dvec3 sun = glm::normalize(reg.get<Sun>(engine.settings().sun).direction);
  const glm::dvec3 e = params.sun_irradiance, fwd = tf.orientation * glm::dvec3(0, 0, -1);
  const double radius = reg.get<Planet>(planet).reference_radius_m, albedo = params.ground_albedo;
  const double r0 = glm::length(tf.position_m);
  const glm::dvec3 up = tf.position_m / r0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec3 dir = render::pixel_ray(tf.orientation, geo::deg_to_rad(cc.fov_y_deg), w, h, x, y);
      if (glm::dot(dir, sun) > std::cos(4.0 * params.sun_angular_radius_rad)) continue;  // the sun's disc
      const float z = depth.pixel(x, y)[0];
      glm::dvec3 exact;
      bool ground = false;
      double dg = -1.0;
      glm::dvec3 n;
      if (z > 0.0f) {
        n = glm::normalize(tf.position_m + dir * (cc.near_m / z / glm::dot(dir, fwd)));
        ground = true;
      } else {
        double b = glm::dot(tf.position_m, dir), c = r0 * r0 - radius * radius, disc = b * b - c;
        if (disc >= 0.0 && -b - std::sqrt(disc) > 0.0) {
          dg = c / (-b + std::sqrt(disc));
          n = glm::normalize(tf.position_m + dir * dg);
          ground = true;
        }
      }
      if (ground) {
        const glm::dvec3 rel = n * radius - tf.position_m;  // the surface point, on the sphere
        const double d = glm::length(rel);
        const glm::dvec3 dt = rel / d;
        auto seg = ref.evaluate(r0, glm::dot(up, dt), glm::dot(up, sun), glm::dot(dt, sun), d);
        glm::dvec3 t_sun = ref.transmittance_to_sun(radius, glm::dot(n, sun));
        exact = (seg.rayleigh + seg.mie +
                 albedo / geo::kPi * std::max(0.0, glm::dot(n, sun)) * t_sun * seg.transmittance) * e;
      } else {
        auto s2 = ref.evaluate(r0, glm::dot(up, dir), glm::dot(up, sun), glm::dot(dir, sun));
        exact = (s2.rayleigh + s2.mie) * e;
      }
      const double lum = (exact.x + exact.y + exact.z) / 3.0;
      if (!(lum > 1e-6 * (e.x + e.y + e.z) / 3.0)) continue;  // dark: night side, space
      const float* g = img.pixel(x, y);
      double rel = 0.0;
      for (int c = 0; c < 3; ++c) rel += std::abs(g[c] - exact[c]) / std::max(exact[c], 1e-12) / 3.0;
      (ground ? out.ground : out.sky).push_back(rel);
    }
  if (method == render::AtmosphereMethod::lut && volume) {
    // What the volume's size and steps cost: its update (independent of the image size),
    // redrawn each frame by lowering the sun by a hundredth of a degree (from space the volume
    // depends on the viewer's radius and the sun's elevation alone: an azimuth redraws nothing).
    std::vector<double> ms, sky_ms, band_ms;
    for (int i = 1; i <= 5; ++i) {
      scene::set_sun_zenith_azimuth(engine, s.sun_zenith_deg + 0.01 * i, s.sun_azimuth_deg);
      r.draw(w, h);
      if (auto it = r.timings().cpu_ms.find("aerial_perspective"); it != r.timings().cpu_ms.end())
        ms.push_back(it->second);
      if (engine.last_stats().counters.count("render.aerial_band_updates"))
        band_ms.push_back(r.timings().cpu_ms.at("aerial_band"));
      if (engine.last_stats().counters.count("render.sky_view_updates"))  // the sun moved: redrawn
        sky_ms.push_back(r.timings().cpu_ms.at("sky_view"));
    }
    std::sort(ms.begin(), ms.end());
    if (!ms.empty()) out.volume_update_ms = ms[ms.size() / 2];
    std::sort(sky_ms.begin(), sky_ms.end());
    if (!sky_ms.empty()) out.sky_view_update_ms = sky_ms[sky_ms.size() / 2];
    std::sort(band_ms.begin(), band_ms.end());
    if (!band_ms.empty()) out.band_update_ms = band_ms[band_ms.size() / 2];
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  bench::BenchArgs args;
  args.width = 200;
  args.height = 150;
  const atmosphere::LutSpec spec;  // the volume's size and steps (the renderer's defaults)
  args.extra = {{"aerial-width", spec.aerial_width}, {"aerial-height", spec.aerial_height},
                {"aerial-slices", spec.aerial_slices}, {"aerial-steps", spec.aerial_steps},
                {"space-steps", spec.space_steps}, {"steps", spec.steps},
                {"space-band-mdeg", static_cast<int>(std::lround(1e3 * spec.space_sky_view_band_deg))},
                {"band-pixels", spec.aerial_band_pixels}, {"band-slices", spec.aerial_band_slices},
                {"band-span-1e4", static_cast<int>(std::lround(1e4 * spec.aerial_band_cell_span))}, {"alt-km", 0}, {"pitch-down-deg", 0}, {"fov-deg", 0}, {"sun-zenith-deg", 0}};  // 0: the scene's own
  args.accepts_scene = true;
  args.parse(argc, argv);
  if (!args.scene.empty() && !scene::find_paper_scene(args.scene)) {
    std::string names;
    for (const auto& s : scene::paper_scenes()) names += (names.empty() ? "" : ", ") + s.name;
    std::fprintf(stderr, "--scene '%s' is not a Figure 4 scene (%s)\n", args.scene.c_str(), names.c_str());
    return 2;
  }
  if (auto problem = atmosphere::lut_spec_error(lut_spec(args))) {
    std::fprintf(stderr, "%s\n", problem->c_str());  // e.g. "lut.steps = 1 is outside [2, 1024]"
    return 2;
  }
  if (args.extra.at("pitch-down-deg") > 90 || args.extra.at("fov-deg") > 170 || args.extra.at("sun-zenith-deg") > 180) {
    std::fprintf(stderr, "--pitch-down-deg is in [1, 90], --fov-deg in [1, 170] and --sun-zenith-deg in [1, 180]\n");
    return 2;
  }
  const int w = args.width, h = args.height;
  const std::filesystem::path out = args.out;
  std::filesystem::create_directories(out);
  auto ctx = render::GlContext::create_headless();
  std::string csv =
      "scene,method,sky_pixels,sky_median,sky_p99,ground_pixels,ground_median,ground_p99,volume_update_ms,"
      "sky_view_update_ms,band_update_ms\n";
  std::printf("# Figure 4 against the single-scattering reference, %dx%d, smooth sphere (%s)\n\n", w, h,
              ctx->renderer().c_str());
  std::printf("| scene | method | sky median %% | sky p99 %% | ground median %% | ground p99 %% | volume update ms | "
              "sky view update ms | band update ms |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& s : scene::paper_scenes())
    for (int k = 0; k < 3 && args.wants(s.name); ++k) {
      // lut with its aerial-perspective volume (the default), lut with a march per planet
      // pixel (--aerial march), and the paper's tables.
      const auto m = k < 2 ? render::AtmosphereMethod::lut : render::AtmosphereMethod::tables;
      const char* name = k == 0 ? "lut" : k == 1 ? "lut, march" : "tables";
      scene::SceneDescription posed = s;
      if (int a = args.extra.at("alt-km")) posed.camera.alt_m = 1e3 * a;
      if (int d = args.extra.at("pitch-down-deg")) posed.camera.pitch_deg = -d;
      if (int f = args.extra.at("fov-deg")) posed.camera.fov_deg = f;
      if (int z = args.extra.at("sun-zenith-deg")) posed.sun_zenith_deg = z;
      Errors e = measure(*ctx, posed, m, k == 0, w, h, args);
      const double sm = 100 * quantile(e.sky, 0.5), s99 = 100 * quantile(e.sky, 0.99);
      const double gm = 100 * quantile(e.ground, 0.5), g99 = 100 * quantile(e.ground, 0.99);
      char update[32] = "-", sky_update[32] = "-", band_update[32] = "-";
      if (e.band_update_ms >= 0.0) std::snprintf(band_update, sizeof band_update, "%.2f", e.band_update_ms);
      if (e.volume_update_ms >= 0.0) std::snprintf(update, sizeof update, "%.2f", e.volume_update_ms);
      if (e.sky_view_update_ms >= 0.0) std::snprintf(sky_update, sizeof sky_update, "%.2f", e.sky_view_update_ms);
      std::printf("| %s | %s | %.3f | %.2f | %.3f | %.2f | %s | %s | %s |\n", s.name.c_str(), name, sm, s99, gm, g99,
                  update, sky_update, band_update);
      std::fflush(stdout);
      char row[256];
      std::snprintf(row, sizeof row, "%s,%s,%zu,%.6g,%.6g,%zu,%.6g,%.6g,%.4g,%.4g,%.4g\n", s.name.c_str(), name,
                    e.sky.size(), sm / 100, s99 / 100, e.ground.size(), gm / 100, g99 / 100, e.volume_update_ms,
                    e.sky_view_update_ms, e.band_update_ms);
      csv += row;
    }
  std::ofstream(out / "figure4_reference.csv") << csv;
  std::printf("\nwrote %s\n", (out / "figure4_reference.csv").string().c_str());
  return 0;
}
