// The sky view's multiple table and its azimuths (LutSpec::sky_view_multiple_azimuth), an
// accuracy knob (issue 12): what each width costs in the CPU's sky view (one core) and what
// it gives up. The multiple part of `--method lut` rows (viewers inside the atmosphere and
// just outside it, through the sky-view table) is held against the same method converged
// in its own discretisation (48 nodes a piece, 192 azimuths in the multiple table): this
// measures the table's resolution, not the method; the method against the Monte Carlo is
// bench_lut_multiple's. Rows: bench/atmosphere/multiple_rows.h's noon, low sun and twilight
// classes, Earth and Mars. Writes CSV, a Markdown table and a gnuplot PNG.
//
//   bench_sky_view_multiple [--out DIR] [--rows N] [--repeat N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../bench_help.h"
#include "orrery/atmosphere/lut.h"
#include "orrery/atmosphere/parameters.h"
#include "orrery/atmosphere/view_classes.h"
#include "multiple_rows.h"

using namespace orrery::atmosphere;
namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

namespace {

double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

struct Errors {
  double median = 0, p99 = 0, max = 0;      // the multiple part, relative to itself
  double total_median = 0, total_max = 0;  // the same difference relative to the whole radiance
};

Errors summarise(std::vector<double> m, std::vector<double> t) {
  Errors e;
  std::sort(m.begin(), m.end());
  std::sort(t.begin(), t.end());
  if (!m.empty()) {
    e.median = m[m.size() / 2];
    e.p99 = m[std::min(m.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(m.size())))];
    e.max = m.back();
  }
  if (!t.empty()) {
    e.total_median = t[t.size() / 2];
    e.total_max = t.back();
  }
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path out = "bench/atmosphere/results";
  int rows = 200, repeat = 5;
  orrery::bench::exit_if_help(argc, argv, "usage: bench_sky_view_multiple [--out DIR] [--rows N] [--repeat N] (N in 1..100000)");
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_sky_view_multiple: %s needs a value\n", a.c_str());
      return 2;
    }
    const std::string v = argv[++i];
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    const bool count = end != v.c_str() && *end == '\0' && n >= 1 && n <= 100000;
    if (a == "--out") {
      out = v;
    } else if ((a == "--rows" || a == "--repeat") && count) {
      (a == "--rows" ? rows : repeat) = static_cast<int>(n);
    } else {
      std::fprintf(stderr,
                   "bench_sky_view_multiple: bad option %s %s (--rows and --repeat take 1..100000)\n"
                   "usage: bench_sky_view_multiple [--out DIR] [--rows N] [--repeat N]\n",
                   a.c_str(), v.c_str());
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    std::fprintf(stderr, "bench_sky_view_multiple: cannot create the output folder %s (%s)\n", out.string().c_str(),
                 ec ? ec.message().c_str() : "not a folder");
    return 1;
  }
  const std::vector<int> widths = {12, 24, 48, 96};
  std::string md =
      "| planet | class | multiple azimuths | sky view ms (one core, with multiple scattering) | multiple part: "
      "median / p99 / max | of the whole radiance: median / max |\n|---|---|---|---|---|---|\n";
  std::ofstream csv(out / "sky_view_multiple.csv");
  csv << "planet,class,multiple_azimuth,sky_view_ms,median,p99,max,total_median,total_max\n";
  std::ofstream dat(out / "sky_view_multiple.dat");
  for (const char* planet : {"earth", "mars"}) {
    const AtmosphereParameters p = preset(planet);
    LutSpec ref_spec;
    ref_spec.steps = 48;
    ref_spec.sky_view_multiple_azimuth = 192;
    LutEvaluator ref(p, ref_spec);
    std::vector<bench::MultipleClass> classes;
    for (const bench::MultipleClass& c : bench::multiple_classes(p))
      if (std::string(c.name) != "space") classes.push_back(c);
    std::vector<std::vector<bench::MultipleRow>> class_rows;
    std::vector<std::vector<LutResult>> class_ref;
    for (const bench::MultipleClass& c : classes) {
      class_rows.push_back(bench::multiple_rows(p, planet, c, rows));
      std::vector<LutResult> r;
      for (const bench::MultipleRow& w : class_rows.back()) r.push_back(ref.evaluate_ray(w.r_m, w.mu, w.mu_s, w.nu, -1.0, true));
      class_ref.push_back(std::move(r));
      std::fprintf(stderr, "%s %s: reference done\n", planet, c.name);
    }
    for (int width : widths) {
      LutSpec spec;
      spec.sky_view_multiple_azimuth = width;
      LutEvaluator lut(p, spec);
      spec.threads = 1;
      LutEvaluator one(p, spec);
      // The median of `repeat` sky views on one thread, each for another sun (the evaluator
      // keeps tables by viewer and sun).
      std::vector<double> t;
      for (int i = 0; i < repeat; ++i) {
        auto t0 = clock_type::now();
        (void)one.sky_view(p.bottom_radius_m + 1000.0, 0.3 + 0.01 * i, true);
        t.push_back(ms_since(t0));
      }
      std::sort(t.begin(), t.end());
      const double frame = t[t.size() / 2];
      for (std::size_t k = 0; k < classes.size(); ++k) {
        std::vector<double> m, tot;
        for (std::size_t i = 0; i < class_rows[k].size(); ++i) {
          const bench::MultipleRow& w = class_rows[k][i];
          const LutResult v = lut.evaluate_ray(w.r_m, w.mu, w.mu_s, w.nu, -1.0, true);
          const LutResult& rf = class_ref[k][i];
          double em = 0.0, et = 0.0;
          bool any = false;
          for (int c = 0; c < 3; ++c) {
            const double whole = rf.rayleigh[c] + rf.mie[c] + rf.multiple[c];
            if (rf.multiple[c] < kShadowRadiance || whole < kShadowRadiance) continue;  // dark: says nothing
            any = true;
            em = std::max(em, std::abs(v.multiple[c] - rf.multiple[c]) / rf.multiple[c]);
            et = std::max(et, std::abs(v.multiple[c] - rf.multiple[c]) / whole);
          }
          if (!any) continue;
          m.push_back(em);
          tot.push_back(et);
        }
        const Errors e = summarise(m, tot);
        char buf[320];
        std::snprintf(buf, sizeof buf, "| %s | %s | %d | %.2f | %.3f / %.2f / %.2f %% | %.3f / %.2f %% |\n", planet,
                      classes[k].name, width, frame, 100 * e.median, 100 * e.p99, 100 * e.max, 100 * e.total_median,
                      100 * e.total_max);
        md += buf;
        csv << planet << "," << classes[k].name << "," << width << "," << frame << "," << e.median << "," << e.p99 << ","
            << e.max << "," << e.total_median << "," << e.total_max << "\n";
        dat << frame << " " << 100 * e.median << " " << 100 * e.p99 << " \"" << planet << " " << classes[k].name << " "
            << width << "\"\n";
      }
      std::fprintf(stderr, "%s: %d azimuths done (sky view %.2f ms)\n", planet, width, frame);
    }
  }
  char note[256];
  std::snprintf(note, sizeof note,
                "\nReference: the lut method at 48 nodes a piece and 192 azimuths in the multiple table; rows: %d per "
                "class (multiple_rows.h), channels under %g (1/sr) left out; sky view ms: the median of %d.\n",
                rows, kShadowRadiance, repeat);
  md += note;
  dat.close();
  {
    std::ofstream gp(out / "sky_view_multiple.gp");
    gp << "set terminal pngcairo size 1000,650\nset output '" << (out / "sky_view_multiple.png").string() << "'\n"
       << "set logscale y\nset grid\nset key off\nset xlabel 'CPU sky view with multiple scattering, ms (one core)'\n"
       << "set ylabel 'multiple part, p99 relative error (%)'\n"
       << "set title 'The sky view multiple table: azimuths against the converged method'\n"
       << "plot '" << (out / "sky_view_multiple.dat").string() << "' using 1:3 with points pt 7, '' using 1:3:4 with labels "
       << "offset 0,0.7 font ',7'\n";
  }
  if (std::system(("gnuplot '" + (out / "sky_view_multiple.gp").string() + "'").c_str()) != 0)
    std::fprintf(stderr, "gnuplot failed (PNG not written); CSV and Markdown are in %s\n", out.string().c_str());
  std::ofstream(out / "sky_view_multiple.md") << md;
  std::fputs(md.c_str(), stdout);
  return 0;
}
