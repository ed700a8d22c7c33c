// The lut method's per-frame and per-parameter-change costs on one core (issue 12 targets:
// sky-view table <= 5 ms, multiple-scattering table <= 50 ms, a parameter change to new tables
// <= 100 ms): median of --repeat runs each. Under `valgrind --tool=callgrind` it gives
// instruction counts, which do not depend on the machine's load.
//   bench_lut_frame [--repeat N] [--threads T] [--params earth|mars] [--only sky-view]
// --only sky-view times the sky view alone (for a profiler: perf record sees nothing else).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "../bench_help.h"
#include "orrery/atmosphere/lut.h"
#include "orrery/atmosphere/tables.h"

using namespace orrery::atmosphere;
using clock_type = std::chrono::steady_clock;

int main(int argc, char** argv) {
  int repeat = 5;
  unsigned threads = 1;
  std::string params = "earth";
  std::string only;
  static const char* usage =
      "usage: bench_lut_frame [--repeat N] [--threads T] [--params earth|mars] [--only sky-view]\n"
      "  --repeat 1..1000 (default 5), --threads 0..256 (0: every core; default 1)";
  orrery::bench::exit_if_help(argc, argv, usage);
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    const std::string v = i + 1 < argc ? argv[i + 1] : "";
    long n = 0;
    bool ok = i + 1 < argc;
    if (ok && a == "--repeat" && (ok = orrery::bench::parse_int(v, 1, 1000, n))) repeat = static_cast<int>(n);
    else if (ok && a == "--threads" && (ok = orrery::bench::parse_int(v, 0, 256, n))) threads = static_cast<unsigned>(n);
    else if (ok && a == "--params") params = v;
    else if (ok && a == "--only" && (ok = v == "sky-view")) only = v;
    else ok = false;
    if (!ok) {
      std::fprintf(stderr, "bench_lut_frame: bad option %s%s%s\n%s\n", a.c_str(), i + 1 < argc ? " " : " (no value)",
                   v.c_str(), usage);
      return 2;
    }
  }
  AtmosphereParameters p;
  try {
    p = preset(params);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_lut_frame: --params: %s\n", e.what());
    return 2;
  }
  LutSpec spec;
  spec.threads = threads;
  auto ms = [](clock_type::time_point t0) {
    return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
  };
  std::vector<double> columns, transmittance, multiple, sky, sky_single, mie_change, rayleigh_change;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  // One sky view a run for another sun (the evaluator keeps tables by viewer and sun), with
  // multiple scattering and without.
  auto time_sky_views = [&]() {
    LutEvaluator lut(p, spec);
    for (int i = 0; i < repeat; ++i) {
      auto t0 = clock_type::now();
      SkyViewTable s = lut.sky_view(p.bottom_radius_m + 1000.0, 0.3 + 0.01 * i, true);
      sky.push_back(ms(t0));
      t0 = clock_type::now();
      s = lut.sky_view(p.bottom_radius_m + 1000.0, 0.3 + 0.01 * i, false);
      sky_single.push_back(ms(t0));
    }
  };
  if (only == "sky-view") {
    time_sky_views();
    std::printf("%s, %u thread(s), median of %d:\n  sky view (%dx%d, %d steps) %.2f ms with multiple scattering, "
                "%.2f ms without\n",
                params.c_str(), threads, repeat, spec.sky_view_azimuth, spec.sky_view_zenith, spec.steps, median(sky),
                median(sky_single));
    return 0;
  }
  for (int i = 0; i < repeat; ++i) {
    // A geometry change (here the Rayleigh scale height): the transmittance is integrated
    // again, from its column densities up.
    AtmosphereParameters q = p;
    q.rayleigh.scale_height_m *= 1.0 + 1e-3 * (i + 1);
    TableSpec ts;
    ts.threads = threads;
    auto t0 = clock_type::now();
    TransmittanceTable t = build_transmittance(q, ts);
    columns.push_back(ms(t0));
    // A coefficient change on the same geometry: the columns are reused.
    q.rayleigh.scattering *= 1.0 + 1e-3 * (i + 1);
    t0 = clock_type::now();
    t = build_transmittance(q, ts);
    transmittance.push_back(ms(t0));
    t0 = clock_type::now();
    MultipleScatteringTable m = build_multiple_scattering(q, t, spec);
    multiple.push_back(ms(t0));
  }
  time_sky_views();
  // Whole parameter changes as the renderer meets them: new tables, then one sky view.
  TableSpec ts;
  ts.threads = threads;
  TransmittanceTable base = build_transmittance(p, ts);
  for (int i = 0; i < repeat; ++i) {
    AtmosphereParameters q = p;  // mie.g: multiple scattering and the sky view
    q.mie.g = q.mie.g * (1.0 - 1e-3 * (i + 1));
    auto t0 = clock_type::now();
    LutEvaluator changed(q, base, spec);
    SkyViewTable s = changed.sky_view(p.bottom_radius_m + 1000.0, 0.3, true);
    mie_change.push_back(ms(t0));
    q = p;  // rayleigh.scattering: the transmittance too (from the kept columns)
    q.rayleigh.scattering *= 1.0 + 1e-3 * (i + 1);
    t0 = clock_type::now();
    LutEvaluator changed2(q, build_transmittance(q, ts), spec);
    s = changed2.sky_view(p.bottom_radius_m + 1000.0, 0.3, true);
    rayleigh_change.push_back(ms(t0));
  }
  std::printf("%s, %u thread(s), median of %d:\n"
              "  transmittance %.1f ms integrated (a geometry change), %.2f ms from kept columns "
              "(a coefficient change)\n"
              "  multiple-scattering table (%dx%d, %d steps) %.1f ms\n"
              "  sky view (%dx%d, %d steps) %.2f ms with multiple scattering, %.2f ms without\n"
              "  a mie.g change to new tables and a sky view %.1f ms; a rayleigh.scattering change %.1f ms\n",
              params.c_str(), threads, repeat, median(columns), median(transmittance), spec.multiple_scattering_s,
              spec.multiple_scattering_h, spec.multiple_scattering_steps, median(multiple), spec.sky_view_azimuth,
              spec.sky_view_zenith, spec.steps, median(sky), median(sky_single), median(mie_change),
              median(rayleigh_change));
  return 0;
}
