// What accuracy costs in time, per method and per class of views (issue 12): the paper's 3D
// table, the improved 3D table and the lut method (sky-view table + aerial perspective, with
// and without multiple scattering), each at several sizes, against the exact single-
// scattering reference, on rows drawn per class: daylight (sun above 6 degrees), low sun
// (0-6 degrees), twilight (0 to -18 degrees), with the sun in the view's vertical plane and
// off it, and terrain segments (viewer 1 m - 10 km up, segments of 100 m - 200 km).
// Reports median and max relative error of the single-scattered radiance (Rayleigh + Mie,
// worst channel), the largest absolute value on rays wholly in shadow, the build time and
// the per-frame table time; and the lut method's total (single + multiple) against the Monte
// Carlo reference. Writes CSV, a Markdown table and a gnuplot PNG.
//
//   bench_lut_accuracy [--out DIR] [--params earth|mars] [--rows N] [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "../bench_help.h"
#include "orrery/atmosphere/evaluator.h"
#include "orrery/atmosphere/lut.h"
#include "orrery/atmosphere/monte_carlo.h"
#include "orrery/atmosphere/reference.h"
#include "orrery/atmosphere/tables.h"
#include "orrery/atmosphere/view_classes.h"
#include "multiple_rows.h"

using namespace orrery::atmosphere;
namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

namespace {

struct Class {
  std::string name;
  std::vector<ViewRow> rows;
};

double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

struct Stats {
  double median = 0, max = 0, shadow_max = 0, worst_ratio = 1;
};
std::string g_method;  // for LUT_BENCH_WORST=threshold: prints the rows above it
Stats measure(const Class& c, const std::function<Rgb(const ViewRow&)>& eval) {
  std::vector<double> errs;
  Stats s;
  for (const ViewRow& row : c.rows) {
    Rgb v = eval(row);
    Rgb ref = row.reference();
    double e = relative_error(row, v);
    if (e < 0.0) {  // wholly in shadow (or nothing to scatter)
      s.shadow_max = std::max(s.shadow_max, std::max({std::abs(v.r), std::abs(v.g), std::abs(v.b)}));
      continue;
    }
    double ref_max = std::max({ref.r, ref.g, ref.b});
    for (int k = 0; k < 3; ++k) {
      if (ref[k] < 1e-6 * ref_max) continue;
      double ratio = v[k] > 0.0 ? std::max(v[k] / ref[k], ref[k] / v[k]) : 1e9;
      s.worst_ratio = std::max(s.worst_ratio, ratio);
    }
    errs.push_back(e);
    if (std::getenv("LUT_BENCH_WORST") && e > std::atof(std::getenv("LUT_BENCH_WORST")))
      std::fprintf(stderr, "  %s %s: r %.1f mu %.5f mu_s %.4f nu %.5f d %.1f ref %.4g lut %.4g err %.3f\n", g_method.c_str(), c.name.c_str(),
                   row.r_m, row.mu, row.mu_s, row.nu, row.d_m, ref.g, v.g, e);
  }
  if (!errs.empty()) {
    std::sort(errs.begin(), errs.end());
    s.median = errs[errs.size() / 2];
    s.max = errs.back();
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path out = "bench_out";
  std::string params_name = "earth";
  int rows = 200;
  bool quick = false;
  orrery::bench::exit_if_help(argc, argv, "usage: bench_lut_accuracy [--out DIR] [--params earth|mars] [--rows N] [--quick]");
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out = next();
    else if (a == "--params") params_name = next();
    else if (a == "--rows") rows = std::atoi(next().c_str());
    else if (a == "--quick") quick = true;
    else {
      std::fprintf(stderr, "unknown option %s\nusage: bench_lut_accuracy [--out DIR] [--params earth|mars] [--rows N] [--quick]\n", a.c_str());
      return 2;
    }
  }
  if (rows < 10) rows = 10;
  AtmosphereParameters p = preset(params_name);
  auto t0 = clock_type::now();
  std::vector<Class> classes;
  for (ViewClass vc : view_classes()) classes.push_back({to_string(vc), make_view_rows(p, vc, rows, 1)});
  std::fprintf(stderr, "reference rows: %.1f s\n", ms_since(t0) / 1e3);
  fs::create_directories(out);
  std::ofstream csv(out / "lut_accuracy.csv");
  csv << "method,size,class,median_rel,max_rel,shadow_max,worst_ratio,build_ms,frame_ms\n";
  std::string md = "| method | size | build ms | per-frame ms |";
  for (const Class& c : classes) md += " " + c.name + " median / max |";
  md += "\n|---|---|---|---|";
  for (std::size_t i = 0; i < classes.size(); ++i) md += "---|";
  md += "\n";
  std::ofstream dat(out / "lut_accuracy.dat");
  std::vector<std::string> plot_titles;
  auto report = [&](const std::string& method, const std::string& size, double build_ms, double frame_ms,
                    const std::function<Rgb(const ViewRow&)>& eval) {
    char title[160];
    std::snprintf(title, sizeof title, "%s %s (build %.0f ms, frame %.1f ms)", method.c_str(), size.c_str(), build_ms,
                  frame_ms);
    plot_titles.push_back(title);
    int class_index = 0;
    g_method = method;
    char buf[256];
    std::snprintf(buf, sizeof buf, "| %s | %s | %.0f | %.2f |", method.c_str(), size.c_str(), build_ms, frame_ms);
    md += buf;
    for (const Class& c : classes) {
      Stats s = measure(c, eval);
      std::snprintf(buf, sizeof buf, " %.2f %% / %.1f %%%s |", 100 * s.median, 100 * s.max,
                    s.shadow_max > 0 ? (" (shadow " + std::to_string(s.shadow_max) + ")").c_str() : "");
      md += buf;
      csv << method << "," << size << "," << c.name << "," << s.median << "," << s.max << "," << s.shadow_max << ","
          << s.worst_ratio << "," << build_ms << "," << frame_ms << "\n";
      dat << class_index++ << " " << std::max(100 * s.median, 1e-4) << " " << std::max(100 * s.max, 1e-4) << "\n";
    }
    dat << "\n\n";
    md += "\n";
    std::fprintf(stderr, "%s %s done\n", method.c_str(), size.c_str());
  };

  // The paper's 3D tables (both mappings).
  std::vector<int> sizes3d = quick ? std::vector<int>{32} : std::vector<int>{32, 64, 128};
  for (Parameterisation par : {Parameterisation::paper, Parameterisation::improved}) {
    for (int n : sizes3d) {
      TableSpec spec;
      spec.parameterisation = par;
      spec.sizes.scattering_h = spec.sizes.scattering_s = spec.sizes.scattering_v = n;
      auto b0 = clock_type::now();
      TableSet tables = TableSet::build(p, spec);
      double build = ms_since(b0);
      Evaluator ev(tables);
      report(std::string("table ") + to_string(par), std::to_string(n) + "^3", build, 0.0, [&](const ViewRow& r) {
        auto res = ev.evaluate_ray(r.r_m, r.mu, r.mu_s, r.nu, r.d_m, Eq8Form::corrected);
        return Rgb(res.rayleigh + res.mie);
      });
    }
  }
  // The lut method at several sky-view sizes and step counts.
  struct LutCase {
    int azimuth, zenith, steps;
  };
  std::vector<LutCase> luts = quick ? std::vector<LutCase>{{96, 128, 12}}
                                    : std::vector<LutCase>{{48, 64, 6}, {96, 128, 8}, {96, 128, 12}, {192, 256, 16}};
  for (LutCase lc : luts) {
    LutSpec spec;
    spec.sky_view_azimuth = lc.azimuth;
    spec.sky_view_zenith = lc.zenith;
    spec.steps = lc.steps;
    auto b0 = clock_type::now();
    LutEvaluator lut(p, spec);
    double build = ms_since(b0);
    spec.threads = 1;
    LutEvaluator one(p, spec);
    // The median of five tables, each for another sun (the evaluator keeps tables by viewer
    // and sun: the same one twice would be a look-up), so that one cold or interrupted call
    // does not make the column.
    auto median_sky_view_ms = [&](bool multiple) {
      std::vector<double> t;
      for (int i = 0; i < 5; ++i) {
        auto f0 = clock_type::now();
        (void)one.sky_view(p.bottom_radius_m + 1000.0, 0.5 + 0.01 * i, multiple);
        t.push_back(ms_since(f0));
      }
      std::sort(t.begin(), t.end());
      return t[t.size() / 2];
    };
    double frame = median_sky_view_ms(true);
    std::string size = std::to_string(lc.azimuth) + "x" + std::to_string(lc.zenith) + ", " + std::to_string(lc.steps) + " steps";
    report("lut single", size, build, frame, [&](const ViewRow& r) {
      auto res = lut.evaluate_ray(r.r_m, r.mu, r.mu_s, r.nu, r.d_m, false);
      return Rgb(res.rayleigh + res.mie);
    });
    // With multiple scattering: its single-scattered part is the same march (the
    // multiple-scattering table adds its own columns); the costs are what changes.
    double frame_single = median_sky_view_ms(false);
    std::fprintf(stderr, "  sky view %s: %.2f ms with multiple scattering, %.2f ms without (one thread); "
                 "multiple-scattering table %.1f ms (all threads)\n", size.c_str(), frame, frame_single,
                 lut.multiple_scattering_build_ms());
  }
  // Multiple scattering: the lut method's total (single + multiple) against the Monte Carlo
  // reference's, on noon, low-sun, twilight and space rows of Earth and Mars.
  std::string ms_md = "\n| planet | class | rows | lut vs Monte Carlo, total radiance: median / max | median MC standard error |\n"
                      "|---|---|---|---|---|\n";
  std::ofstream ms_csv(out / "lut_multiple.csv");
  ms_csv << "planet,class,r_m,mu,mu_s,nu,lut_total_g,mc_total_g,mc_stderr_g,rel_err\n";
  for (const char* planet : {"earth", "mars"}) {
    AtmosphereParameters pp = preset(planet);
    LutEvaluator lut(pp);
    MonteCarloOptions mo;
    mo.samples = quick ? 4000 : 20000;
    MonteCarloReference mc(pp, mo);
    for (const bench::MultipleClass& mc_class : bench::multiple_classes(pp)) {
      std::vector<double> errs, ses;
      const std::vector<bench::MultipleRow> rows = bench::multiple_rows(pp, planet, mc_class, quick ? 3 : 6);
      for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
        const double r = rows[i].r_m, mu = rows[i].mu, mu_s = rows[i].mu_s, nu = rows[i].nu;
        LutResult l = lut.evaluate_ray(r, mu, mu_s, nu, -1.0, true);
        MonteCarloResult m = mc.evaluate(r, mu, mu_s, nu, kWholeRay, i);
        Rgb lt = l.rayleigh + l.mie + l.multiple, mt = m.rayleigh + m.mie + m.multiple;
        double e = 0.0, se = 0.0;
        for (int k = 0; k < 3; ++k) {
          // Channels the path tracer cannot resolve (under 3 standard errors) say nothing.
          if (mt[k] < std::max(kShadowRadiance, 3.0 * m.stderr_total[k])) continue;
          e = std::max(e, std::abs(lt[k] - mt[k]) / mt[k]);
          se = std::max(se, m.stderr_total[k] / mt[k]);
        }
        if (std::max({mt.r, mt.g, mt.b}) < kShadowRadiance) continue;
        errs.push_back(e);
        ses.push_back(se);
        ms_csv << planet << "," << mc_class.name << "," << r << "," << mu << "," << mu_s << "," << nu << "," << lt.g << ","
               << mt.g << "," << m.stderr_total.g << "," << e << "\n";
      }
      std::sort(errs.begin(), errs.end());
      std::sort(ses.begin(), ses.end());
      char buf[256];
      std::snprintf(buf, sizeof buf, "| %s | %s | %zu | %.1f %% / %.1f %% | %.2f %% |\n", planet, mc_class.name, errs.size(),
                    errs.empty() ? 0.0 : 100 * errs[errs.size() / 2], errs.empty() ? 0.0 : 100 * errs.back(),
                    ses.empty() ? 0.0 : 100 * ses[ses.size() / 2]);
      ms_md += buf;
      std::fprintf(stderr, "multiple scattering %s %s done\n", planet, mc_class.name);
    }
  }
  md += ms_md;
  dat.close();
  {
    std::ofstream gp(out / "lut_accuracy.gp");
    gp << "set terminal pngcairo size 1200,700\nset output '" << (out / "lut_accuracy.png").string() << "'\n"
       << "set logscale y\nset grid\nset key outside below\nset ylabel 'median relative error (%)'\n"
       << "set title 'Single scattering against the exact reference, per class of views (" << params_name << ")'\n"
       << "set xtics (";
    for (std::size_t i = 0; i < classes.size(); ++i) gp << (i ? ", " : "") << "'" << classes[i].name << "' " << i;
    gp << ") rotate by -20\nplot ";
    for (std::size_t i = 0; i < plot_titles.size(); ++i)
      gp << (i ? ", " : "") << "'" << (out / "lut_accuracy.dat").string() << "' index " << i
         << " using 1:2 with linespoints title '" << plot_titles[i] << "'";
    gp << "\n";
  }
  if (std::system(("gnuplot '" + (out / "lut_accuracy.gp").string() + "'").c_str()) != 0)
    std::fprintf(stderr, "gnuplot failed (PNG not written); CSV and Markdown are in %s\n", out.string().c_str());
  std::ofstream(out / "lut_accuracy.md") << md;
  std::fputs(md.c_str(), stdout);
  return 0;
}
