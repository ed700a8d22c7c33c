// Reproduces the paper's Table 1 shape on this machine: frames per second of the whole
// system (terrain LOD + culling + sky + planet passes) for Earth (257^2 x 24 x 12 tiles)
// and Mars (65^2 x 24 x 12), outside and inside the atmosphere, with the atmosphere and
// without it ("terrain only"), on a short fixed flight. Then the atmosphere's cost (frame
// time with minus without) against the terrain's triangle count, by pixel error. Then every
// method (none, tables, lut, both ray marchers) on the same flights, side by side.
//   bench_table1 [--out DIR] [--frames K] [--width W --height H]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <iterator>
#include <vector>

#include "bench_args.h"
#include "orrery/core/engine.h"
#include "orrery/core/file_util.h"
#include "orrery/render/context.h"
#include "orrery/render/renderer.h"
#include "orrery/scene/scene.h"

using namespace orrery;
using clock_type = std::chrono::steady_clock;

struct Result {
  double frame_ms = 0, sky_ms = 0, planet_ms = 0, update_ms = 0;
  double triangles = 0;
};

static Result fly(render::GlContext& ctx, const std::string& planet, scene::CameraPose pose,
                  render::AtmosphereMethod method, double pixel_error, int frames, int w, int h) {
  Engine engine;
  scene::create_planet(engine, planet);
  Entity cam = scene::create_camera(engine, pose);
  scene::set_sun_zenith_azimuth(engine, 50, 120);
  engine.patch_settings([&](SceneSettings& s) { s.terrain_pixel_error = pixel_error; });
  scene::set_viewport(engine, w, h);
  render::RendererOptions opt;
  opt.method = method;
  opt.measure_passes = true;
  render::Renderer r(engine, ctx, opt);
  engine.update(0);
  r.draw(w, h);  // warm-up: tables, tiles, shaders
  Result res;
  for (int f = 0; f < frames; ++f) {
    // A slow forward flight: the LOD is reselected every frame.
    pose.lon_deg += (pose.alt_m > 1e6 ? 0.2 : 0.002);
    scene::set_camera_pose(engine, cam, pose);
    auto t0 = clock_type::now();
    const FrameStats& st = engine.update(1.0 / 30);
    double upd = std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
    r.draw(w, h);
    double total = std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
    (void)st;
    res.update_ms += upd / frames;
    res.frame_ms += total / frames;
    auto ms = [&](const char* p) {
      auto it = r.timings().cpu_ms.find(p);
      return it == r.timings().cpu_ms.end() ? 0.0 : it->second;
    };
    // The sky pass; with lut the per-frame tables and the shade pass, which lights sky and
    // planet once per pixel (as orrery render's sky_ms column).
    res.sky_ms += (ms("sky") + ms("sky_view") + ms("aerial_perspective") + ms("shade")) / frames;
    res.planet_ms += ms("planet") / frames;
    res.triangles += double(engine.last_stats().counter("terrain.triangles")) / frames;  // terrain only, as the paper
  }
  return res;
}

int main(int argc, char** argv) {
  bench::BenchArgs args;
  args.frames = 10;
  args.parse(argc, argv);
  const std::filesystem::path out = args.out;
  const int frames = args.frames, width = args.width, height = args.height;
  ensure_writable_directory(out);
  auto ctx = render::GlContext::create_headless();
  std::printf("# Table 1 on %s, %dx%d, %d frames per row\n", ctx->renderer().c_str(), width, height, frames);
  struct View {
    const char* planet;
    const char* where;
    scene::CameraPose pose;
  };
  const View views[] = {
      {"earth", "outside", {20, 10, 1.5e7, 0, -90, 45}},
      {"earth", "inside", {46.4, 8.6, 3000, 80, -1.5, 60}},
      {"mars", "outside", {10, -60, 1.0e7, 0, -90, 45}},
      {"mars", "inside", {-12, -72, 12000, 0, -12, 60}},
  };
  std::string csv = "planet,view,atmosphere,frame_ms,fps,update_ms,sky_ms,planet_ms,triangles\n";
  std::string md = "| planet | view | fps with atmosphere | fps terrain only | atmosphere share of the frame | triangles |\n|---|---|---|---|---|---|\n";
  for (const auto& v : views) {
    Result with = fly(*ctx, v.planet, v.pose, render::AtmosphereMethod::tables, 1.0, frames, width, height);
    Result without = fly(*ctx, v.planet, v.pose, render::AtmosphereMethod::none, 1.0, frames, width, height);
    for (int a = 0; a < 2; ++a) {
      const Result& r = a ? without : with;
      char line[256];
      std::snprintf(line, sizeof line, "%s,%s,%s,%.3f,%.3f,%.3f,%.3f,%.3f,%.0f\n", v.planet, v.where, a ? "no" : "yes",
                    r.frame_ms, 1000 / r.frame_ms, r.update_ms, r.sky_ms, r.planet_ms, r.triangles);
      csv += line;
    }
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %s | %.2f | %.2f | %.0f %% | %.0f |\n", v.planet, v.where,
                  1000 / with.frame_ms, 1000 / without.frame_ms,
                  100 * (with.frame_ms - without.frame_ms) / with.frame_ms, with.triangles);
    md += line;
    std::printf("%s", line);
    std::fflush(stdout);
  }
  // The atmosphere's cost against the triangle count (Earth, inside view).
  md += "\n| pixel error | triangles | frame ms with | frame ms without | atmosphere ms |\n|---|---|---|---|---|\n";
  csv += "\npixel_error,triangles,frame_ms_with,frame_ms_without,atmosphere_ms\n";
  for (double px : {8.0, 4.0, 2.0, 1.0, 0.5}) {
    Result with = fly(*ctx, "earth", views[1].pose, render::AtmosphereMethod::tables, px, frames, width, height);
    Result without = fly(*ctx, "earth", views[1].pose, render::AtmosphereMethod::none, px, frames, width, height);
    char line[256];
    std::snprintf(line, sizeof line, "| %.1f | %.0f | %.2f | %.2f | %.2f |\n", px, with.triangles, with.frame_ms,
                  without.frame_ms, with.frame_ms - without.frame_ms);
    md += line;
    std::printf("%s", line);
    std::snprintf(line, sizeof line, "%.1f,%.0f,%.3f,%.3f,%.3f\n", px, with.triangles, with.frame_ms, without.frame_ms,
                  with.frame_ms - without.frame_ms);
    csv += line;
    std::fflush(stdout);
  }
  // Every method on the same flights, side by side: frame ms, and each as a multiple of
  // the frame without an atmosphere.
  const render::AtmosphereMethod methods[] = {render::AtmosphereMethod::none, render::AtmosphereMethod::tables,
                                              render::AtmosphereMethod::lut, render::AtmosphereMethod::raymarch_fragment,
                                              render::AtmosphereMethod::raymarch_vertex};
  md += "\n| planet | view |";
  for (auto m : methods) md += std::string(" ") + render::to_string(m) + " ms |";
  md += " lut / none | tables / none | tables / lut |\n|---|---|";
  for (std::size_t k = 0; k < std::size(methods) + 3; ++k) md += "---|";
  md += "\n";
  std::string csv_m = "planet,view,method,frame_ms,fps,update_ms,sky_ms,planet_ms,triangles\n";
  for (const auto& v : views) {
    std::vector<double> ms;
    md += std::string("| ") + v.planet + " | " + v.where + " |";
    for (auto m : methods) {
      Result r = fly(*ctx, v.planet, v.pose, m, 1.0, frames, width, height);
      ms.push_back(r.frame_ms);
      char line[256];
      std::snprintf(line, sizeof line, "%s,%s,%s,%.3f,%.3f,%.3f,%.3f,%.3f,%.0f\n", v.planet, v.where,
                    render::to_string(m), r.frame_ms, 1000 / r.frame_ms, r.update_ms, r.sky_ms, r.planet_ms, r.triangles);
      csv_m += line;
      std::snprintf(line, sizeof line, " %.1f |", r.frame_ms);
      md += line;
    }
    char line[128];
    std::snprintf(line, sizeof line, " %.2fx | %.2fx | %.2fx |\n", ms[2] / ms[0], ms[1] / ms[0], ms[1] / ms[2]);
    md += line;
    std::printf("%s %s: none %.1f, tables %.1f, lut %.1f, raymarch-fragment %.1f, raymarch-vertex %.1f ms\n",
                v.planet, v.where, ms[0], ms[1], ms[2], ms[3], ms[4]);
    std::fflush(stdout);
  }
  write_file_atomic(out / "table1_methods.csv", csv_m);
  write_file_atomic(out / "table1.csv", csv);
  write_file_atomic(out / "table1.md", md);
  std::printf("\n%s\nwrote %s and %s\n", md.c_str(), (out / "table1.csv").c_str(), (out / "table1.md").c_str());
  return 0;
}
