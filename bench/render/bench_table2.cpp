// Reproduces the paper's Table 2 side by side in one run: the atmosphere alone on two
// spheres (sky shell + planet) of N^2 vertices at 800x600, the precomputed-table method
// against ray marching of Eq. 5 per vertex (O'Neil 2005, what the paper compared against)
// and per fragment. Writes CSV and Markdown; prints the table.
//   bench_table2 [--out DIR] [--frames K] [--width W --height H] [--view-samples N]
#include <chrono>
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
#include "orrery/render/scene.h"

using namespace orrery;

int main(int argc, char** argv) {
  std::filesystem::path out = "bench_out";
  int frames = 5, width = 800, height = 600, view_samples = 32, light_samples = 8;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    if (a == "--out") out = argv[i + 1];
    else if (a == "--frames") frames = std::atoi(argv[i + 1]);
    else if (a == "--width") width = std::atoi(argv[i + 1]);
    else if (a == "--height") height = std::atoi(argv[i + 1]);
    else if (a == "--view-samples") view_samples = std::atoi(argv[i + 1]);
    else if (a == "--light-samples") light_samples = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  ensure_writable_directory(out);
  auto ctx = render::GlContext::create_headless();
  std::printf("# Table 2 on %s, %dx%d, %d frames each, ray marchers %d view x %d light samples\n",
              ctx->renderer().c_str(), width, height, frames, view_samples, light_samples);
  struct Row {
    int n;
    std::string method;
    double ms;
  };
  std::vector<Row> rows;
  for (int n : {128, 256, 512}) {
    for (auto method : {render::AtmosphereMethod::tables, render::AtmosphereMethod::raymarch_vertex,
                        render::AtmosphereMethod::raymarch_fragment}) {
      Engine engine;
      scene::create_planet(engine, "earth", {true, false});  // the paper's two plain spheres
      // Outside the atmosphere, the planet filling most of the view (the paper's setting).
      scene::create_camera(engine, {30, 0, 9e6, 0, -90, 60});
      scene::set_sun_zenith_azimuth(engine, 45, 90);
      engine.update(0);  // builds the tables (not timed here: see the atmosphere benchmark)
      render::RendererOptions opt;
      opt.method = method;
      opt.sky_geometry = render::SkyGeometry::sphere;
      opt.view_samples = view_samples;
      opt.light_samples = light_samples;
      opt.planet_rings = n - 1;  // N x N vertices
      opt.planet_segments = n - 1;
      opt.sky_rings = n - 1;
      opt.sky_segments = n - 1;
      opt.measure_passes = true;
      opt.force_sphere = true;
      render::Renderer r(engine, *ctx, opt);
      r.draw(width, height);  // warm-up: shader compile, buffer allocation
      double total = 0;
      for (int f = 0; f < frames; ++f) {
        engine.update(1.0 / 30);
        r.draw(width, height);
        total += r.timings().total_ms;
      }
      rows.push_back({n, render::to_string(method), total / frames});
      std::printf("N=%4d %-18s %9.2f ms  %8.2f fps\n", n, render::to_string(method), total / frames,
                  1000.0 / (total / frames));
      std::fflush(stdout);
    }
  }
  std::string csv = "vertices_per_sphere,method,frame_ms,fps\n";
  std::string md = "| N^2 | tables fps | per-vertex march fps | per-fragment march fps | tables / per-vertex | tables / per-fragment |\n|---|---|---|---|---|---|\n";
  for (const auto& r : rows)
    csv += std::to_string(r.n) + "^2," + r.method + "," + std::to_string(r.ms) + "," + std::to_string(1000.0 / r.ms) + "\n";
  for (std::size_t i = 0; i + 2 < rows.size(); i += 3) {
    char line[256];
    std::snprintf(line, sizeof line, "| %d^2 | %.2f | %.2f | %.2f | %.2fx | %.2fx |\n", rows[i].n, 1000 / rows[i].ms,
                  1000 / rows[i + 1].ms, 1000 / rows[i + 2].ms, rows[i + 1].ms / rows[i].ms, rows[i + 2].ms / rows[i].ms);
    md += line;
  }
  write_file_atomic(out / "table2.csv", csv);
  write_file_atomic(out / "table2.md", md);
  std::printf("\n%s\nwrote %s and %s\n", md.c_str(), (out / "table2.csv").c_str(), (out / "table2.md").c_str());
  return 0;
}
