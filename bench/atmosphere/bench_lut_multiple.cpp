// The lut method's multiple scattering alone against the Monte Carlo path tracer's orders
// >= 2 (issue 12), per class of views, Earth and Mars: where Hillaire's isotropic last
// scattering is off, and by how much. Not a test.
//   bench_lut_multiple [--samples N] [--rows N] [--planet earth|mars|both] [--ms-size S H]
//                      [--ms-steps N] [--albedo A] [--isotropic]
// (--isotropic: Hillaire's isotropic closure, LutSpec::multiple_scattering_shape off;
// BENCH_VERBOSE=1 prints each row's green values)
// Prints one line per row (the worst resolved channel's relative error of the multiple
// part and of the total) and a table per class: median / max of both.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "../bench_help.h"
#include "orrery/atmosphere/lut.h"
#include "orrery/atmosphere/monte_carlo.h"
#include "orrery/atmosphere/parameters.h"
#include "orrery/atmosphere/reference.h"
#include "orrery/atmosphere/view_classes.h"
#include "multiple_rows.h"

using namespace orrery::atmosphere;

int main(int argc, char** argv) {
  std::uint64_t samples = 20000;
  int rows = 6;
  std::string which = "both";
  LutSpec spec;
  std::optional<double> albedo;  // unset: the preset's
  orrery::bench::exit_if_help(argc, argv,
                              "usage: bench_lut_multiple [--samples N] [--rows N] [--planet earth|mars|both] [--ms-size S H] "
                              "[--ms-steps N] [--albedo A] [--isotropic]");
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "option %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--samples") samples = std::strtoull(value().c_str(), nullptr, 10);
    else if (a == "--rows") rows = std::atoi(value().c_str());
    else if (a == "--planet") which = value();
    else if (a == "--ms-size") {
      spec.multiple_scattering_s = std::atoi(value().c_str());
      spec.multiple_scattering_h = std::atoi(value().c_str());
    } else if (a == "--albedo") {
      const std::string v = value();
      char* end = nullptr;
      albedo = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(*albedo >= 0.0 && *albedo <= 1.0)) {
        std::fprintf(stderr, "bench_lut_multiple: --albedo '%s' is not a number in [0, 1]\n", v.c_str());
        return 2;
      }
    } else if (a == "--ms-steps") spec.multiple_scattering_steps = std::atoi(value().c_str());
    else if (a == "--isotropic") spec.multiple_scattering_shape = false;
    else {
      std::fprintf(stderr, "unknown option %s\nusage: bench_lut_multiple [--samples N] [--rows N] [--planet earth|mars|both] [--ms-size S H] [--ms-steps N] [--albedo A] [--isotropic]\n",
                   a.c_str());
      return 2;
    }
  }
  if (samples == 0 || rows <= 0 || (which != "earth" && which != "mars" && which != "both")) {
    std::fprintf(stderr, "bench_lut_multiple: --samples and --rows must be >= 1, --planet earth|mars|both\n");
    return 2;
  }
  if (auto problem = lut_spec_error(spec)) {
    std::fprintf(stderr, "bench_lut_multiple: %s\n", problem->c_str());
    return 2;
  }
  std::string md = "| planet | class | rows | multiple part: median / max | total: median / max | median MC stderr (total) |\n"
                   "|---|---|---|---|---|---|\n";
  for (const char* planet : {"earth", "mars"}) {
    if (which != "both" && which != planet) continue;
    AtmosphereParameters pp = preset(planet);
    if (albedo) pp.ground_albedo = *albedo;
    LutEvaluator lut(pp, spec);
    MonteCarloOptions mo;
    mo.samples = samples;
    MonteCarloReference mc(pp, mo);
    for (const bench::MultipleClass& c : bench::multiple_classes(pp)) {
      std::vector<double> em, et, se;
      const std::vector<bench::MultipleRow> table_rows = bench::multiple_rows(pp, planet, c, rows);
      for (int i = 0; i < rows; ++i) {
        const double h = table_rows[i].h_m, r = table_rows[i].r_m, mu = table_rows[i].mu, mu_s = table_rows[i].mu_s,
                     nu = table_rows[i].nu;
        LutResult l = lut.evaluate_ray(r, mu, mu_s, nu, -1.0, true);
        MonteCarloResult m = mc.evaluate(r, mu, mu_s, nu, kWholeRay, static_cast<std::uint64_t>(i));
        Rgb lt = l.rayleigh + l.mie + l.multiple, mt = m.rayleigh + m.mie + m.multiple;
        double e_m = 0, e_t = 0, s = 0;
        bool any = false;
        for (int k = 0; k < 3; ++k) {
          if (mt[k] < std::max(kShadowRadiance, 3.0 * m.stderr_total[k])) continue;
          any = true;
          double rel_t = std::abs(lt[k] - mt[k]) / mt[k];
          e_t = std::max(e_t, rel_t);
          if (m.multiple[k] > 3.0 * m.stderr_total[k]) {
            double rel_m = (l.multiple[k] - m.multiple[k]) / m.multiple[k];
            if (std::abs(rel_m) > std::abs(e_m)) e_m = rel_m;
          }
          s = std::max(s, m.stderr_total[k] / mt[k]);
        }
        if (std::getenv("BENCH_VERBOSE"))
          std::printf("  lut R %.3e M %.3e ms %.3e | mc R %.3e M %.3e ms %.3e (stderr %.1e)  [green] total lut %.3e %.3e %.3e mc %.3e %.3e %.3e\n", l.rayleigh.g, l.mie.g,
                      l.multiple.g, m.rayleigh.g, m.mie.g, m.multiple.g, m.stderr_total.g, (l.rayleigh + l.mie + l.multiple).r, (l.rayleigh + l.mie + l.multiple).g, (l.rayleigh + l.mie + l.multiple).b, (m.rayleigh + m.mie + m.multiple).r, (m.rayleigh + m.mie + m.multiple).g, (m.rayleigh + m.mie + m.multiple).b);
        if (!any) continue;
        em.push_back(std::abs(e_m));
        et.push_back(e_t);
        se.push_back(s);
        std::printf("%s %-8s h %8.0f mu %+.3f mu_s %+.3f nu %+.3f  multiple %+7.1f %%  total %6.1f %%  (stderr %.1f %%)\n", planet,
                    c.name, h, mu, mu_s, nu, 100 * e_m, 100 * e_t, 100 * s);
        std::fflush(stdout);
      }
      auto med = [](std::vector<double> v) { std::sort(v.begin(), v.end()); return v.empty() ? 0.0 : v[v.size() / 2]; };
      auto mx = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
      char buf[256];
      std::snprintf(buf, sizeof buf, "| %s | %s | %zu | %.1f %% / %.1f %% | %.1f %% / %.1f %% | %.2f %% |\n", planet, c.name, em.size(),
                    100 * med(em), 100 * mx(em), 100 * med(et), 100 * mx(et), 100 * med(se));
      md += buf;
    }
  }
  std::fputs(md.c_str(), stdout);
  return 0;
}
