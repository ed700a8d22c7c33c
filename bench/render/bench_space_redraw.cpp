// What LutSpec::space_redraw_tolerance buys a moving far viewer, and what it costs in
// accuracy (issue 13): earth_space's camera flies along its orbit (--step-mdeg milli-degrees
// of latitude a frame, default 2: 0.9 km at 20,000 km up, 3.5e-5 radians of the sun's angle;
// a real orbit there turns 2.4e-6 radians a frame at 60 fps) for --frames frames, with the
// tolerance at 0, 1e-5, 1e-4 (the default) and 1e-3, and as session 13 drew it (the ring
// marched per pixel, the volume redrawn on every move; its tolerance column -1 in the CSV).
// Per tolerance: the frame's median time,
// how many frames redrew the viewer's sky-view table and its volume by azimuth and impact
// parameter, and the last frame's HDR image against a renderer that drew its tables for that
// very pose (median and maximum relative difference over the pixels brighter than 1e-4). The
// frame times include the GPU's (RendererOptions::measure_passes).
// Prints a Markdown table and writes DIR/space_redraw.csv (and DIR/space_redraw.png with
// gnuplot, if it is installed). Benchmarks are not tests.
//   bench_space_redraw [--out DIR] [--frames K] [--width W] [--height H] [--step-mdeg N]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_args.h"
#include "orrery/core/engine.h"
#include "orrery/core/file_util.h"
#include "orrery/render/context.h"
#include "orrery/render/renderer.h"
#include "orrery/scene/paper_scenes.h"
#include "orrery/scene/scene.h"

using namespace orrery;

namespace {

struct Run {
  double frame_ms = 0.0, max_ms = 0.0;
  int sky_view_redraws = 0, volume_redraws = 0;
  std::vector<float> last;  // the last frame's HDR image
};

scene::CameraPose pose_at(const scene::SceneDescription& s, int frame, double step_deg) {
  scene::CameraPose p = s.camera;
  p.lat_deg += step_deg * frame;
  return p;
}

// band_deg < 0: the spec's space_sky_view_band_deg.
Run fly(render::GlContext& ctx, const scene::SceneDescription& s, double tolerance, int first, int frames,
        double step_deg, int w, int h, double band_deg = -1.0) {
  Engine engine;
  scene::build_scene(engine, s);
  scene::set_viewport(engine, w, h);
  Entity cam = scene::active_camera(engine);
  render::RendererOptions opt;
  opt.lut.space_redraw_tolerance = tolerance;
  if (band_deg >= 0.0) opt.lut.space_sky_view_band_deg = band_deg;
  opt.measure_passes = true;  // glFinish after each pass: the frame's time includes the GPU's
  render::Renderer r(engine, ctx, opt);
  Run out;
  std::vector<double> ms;
  for (int f = first; f < first + frames; ++f) {
    scene::set_camera_pose(engine, cam, pose_at(s, f, step_deg));
    engine.update(0.0);
    r.draw(w, h);
    const FrameStats& st = engine.last_stats();
    out.sky_view_redraws += st.counters.count("render.sky_view_updates") ? 1 : 0;
    out.volume_redraws += st.counters.count("render.aerial_perspective_updates") ? 1 : 0;
    if (f > first) ms.push_back(r.timings().total_ms);  // the first frame compiles and uploads
  }
  std::sort(ms.begin(), ms.end());
  if (!ms.empty()) out.frame_ms = ms[ms.size() / 2], out.max_ms = ms.back();
  out.last = r.read_hdr().rgba;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  bench::BenchArgs args;
  args.frames = 30;
  args.extra = {{"step-mdeg", 2}};
  args.parse(argc, argv);
  if (args.frames < 2) {
    std::fprintf(stderr, "--frames must be at least 2 (the first frame compiles the shaders)\n");
    return 2;
  }
  const double step_deg = 1e-3 * args.extra.at("step-mdeg");
  const int w = args.width, h = args.height;
  const scene::SceneDescription& s = *scene::find_paper_scene("earth_space");
  auto ctx = render::GlContext::create_headless();
  std::filesystem::create_directories(args.out);
  // The last pose drawn from scratch: its tables are exact for it.
  const Run fresh = fly(*ctx, s, 0.0, args.frames - 1, 1, step_deg, w, h);
  std::printf("# earth_space flying %.3f degrees of latitude a frame, %d frames, %dx%d (%s)\n\n", step_deg,
              args.frames, w, h, ctx->renderer().c_str());
  std::printf("| tolerance | frame ms (median) | frame ms (max) | sky-view redraws | volume redraws | last frame "
              "against fresh tables: median | max |\n|---|---|---|---|---|---|---|\n");
  std::string csv = "tolerance,frame_ms,frames,sky_view_redraws,volume_redraws,median_rel,max_rel,max_frame_ms\n";
  // The last row: session 13's frame, the ring marched per pixel (a 1 degree band for the
  // table) and the volume redrawn on every move.
  for (double tol : {0.0, 1e-5, 1e-4, 1e-3, -1.0}) {
    const bool marched = tol < 0.0;
    const Run run = fly(*ctx, s, marched ? 0.0 : tol, 0, args.frames, step_deg, w, h, marched ? 1.0 : -1.0);
    std::vector<double> rel;
    for (std::size_t i = 0; i < run.last.size() && i < fresh.last.size(); ++i)
      if (i % 4 != 3 && fresh.last[i] > 1e-4f)
        rel.push_back(std::abs(double(run.last[i]) - double(fresh.last[i])) / double(fresh.last[i]));
    std::sort(rel.begin(), rel.end());
    const double median = rel.empty() ? 0.0 : rel[rel.size() / 2], max = rel.empty() ? 0.0 : rel.back();
    char name[48];
    std::snprintf(name, sizeof name, marched ? "0, the ring marched" : "%g", tol);
    std::printf("| %s | %.2f | %.2f | %d of %d | %d of %d | %.2e | %.2e |\n", name, run.frame_ms, run.max_ms,
                run.sky_view_redraws, args.frames, run.volume_redraws, args.frames, median, max);
    std::fflush(stdout);
    char row[160];
    std::snprintf(row, sizeof row, "%g,%.4f,%d,%d,%d,%.6g,%.6g,%.4f\n", tol, run.frame_ms, args.frames,
                  run.sky_view_redraws, run.volume_redraws, median, max, run.max_ms);
    csv += row;
  }
  const std::filesystem::path csv_path = args.out / "space_redraw.csv";
  write_file_atomic(csv_path, csv);
  std::printf("\nwrote %s\n", csv_path.string().c_str());
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    const std::filesystem::path png = args.out / "space_redraw.png", gp = args.out / "space_redraw.gp";
    const std::string tmp = png.string() + ".tmp";
    write_file_atomic(gp, "set terminal pngcairo size 720,420\nset output '" + tmp +
                              "'\nset datafile separator ','\nset logscale y\nset xlabel 'frame ms (median)'\n"
                              "set ylabel 'max relative difference to fresh tables'\nset key off\n"
                              "plot '" + csv_path.string() +
                              "' every ::1 using 2:($7 > 0 ? $7 : 1e-9):(sprintf('%g', $1)) with labels point pt 7 "
                              "offset 1,1\n");
    if (std::system(("gnuplot '" + gp.string() + "'").c_str()) == 0) {
      std::filesystem::rename(tmp, png);
      std::printf("wrote %s\n", png.string().c_str());
    } else {
      std::fprintf(stderr, "bench_space_redraw: gnuplot failed on %s; no plot\n", gp.string().c_str());
    }
  }
  return 0;
}
