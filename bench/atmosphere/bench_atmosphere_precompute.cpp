// What accuracy costs in time: precompute time of the paper's tables (all cores) and
// their error against the exact reference, for table sizes 32^3..256^3, sample counts
// 16..1024 and both parameterisations. Writes CSV, a Markdown table and a gnuplot PNG.
//
//   bench_atmosphere_precompute [--out DIR] [--params earth|earth-paper|mars]
//                               [--rows N] [--quick] [--only SIZE SAMPLES]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../bench_help.h"
#include "orrery/atmosphere/evaluator.h"
#include "orrery/atmosphere/reference.h"
#include "orrery/atmosphere/tables.h"
#include "orrery/core/parallel.h"

using namespace orrery::atmosphere;
namespace fs = std::filesystem;

namespace {

struct Row {
  double r, mu, mu_s, nu;
  Rgb ref;  // total single-scattered radiance (Rayleigh + Mie), per unit irradiance
};

// Daylight views (mu_s >= 0.1) with the sun in the view's vertical plane on the table's
// side (flaw A excluded), altitudes denser near the ground (60 km * U^2, at least
// kMinAltitudeM: below that the float radius, 0.5 m steps, dominates). Fixed seed.
constexpr double kMinAltitudeM = 100.0;
std::vector<Row> make_rows(const AtmosphereParameters& p, int count, double altitude_power) {
  std::mt19937_64 rng(20070101);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  ReferenceIntegrator ref(p);
  std::vector<Row> rows;
  while (static_cast<int>(rows.size()) < count) {
    double h = (p.top_radius_m - p.bottom_radius_m) * std::pow(u01(rng), altitude_power);
    double r = p.bottom_radius_m + std::max(h, kMinAltitudeM);
    double mu = 2.0 * u01(rng) - 1.0;
    double mu_s = 0.1 + 0.9 * u01(rng);
    double nu = mu * mu_s + std::sqrt((1.0 - mu * mu) * (1.0 - mu_s * mu_s));
    auto res = ref.evaluate(r, mu, mu_s, nu);
    Rgb total = res.rayleigh + res.mie;
    if (!(total.r > 0.0)) continue;
    rows.push_back({r, mu, mu_s, nu, total});
  }
  return rows;
}

struct Result {
  std::string parameterisation;
  int size, samples;
  double transmittance_ms, scattering_ms, total_ms;
  double cpu_ms;  // process CPU time of the fastest build (all threads together)
  double mean_err, p95_err, max_err;
  double mean_err_uniform;  // the same views with altitudes uniform in [100 m, top]
};

struct Errors {
  double mean, p95, max;
};
Errors errors_of(const Evaluator& ev, const std::vector<Row>& rows) {
  std::vector<double> errs;
  for (const Row& row : rows) {
    auto res = ev.evaluate_ray(row.r, row.mu, row.mu_s, row.nu, -1.0, Eq8Form::corrected);
    Rgb got = Rgb(res.rayleigh + res.mie);
    for (int c = 0; c < 3; ++c) errs.push_back(std::abs(got[c] - row.ref[c]) / row.ref[c]);
  }
  std::sort(errs.begin(), errs.end());
  double mean = 0.0;
  for (double e : errs) mean += e;
  mean /= errs.size();
  return {mean, errs[static_cast<std::size_t>(0.95 * (errs.size() - 1))], errs.back()};
}

Result run(const AtmosphereParameters& p, const std::vector<Row>& rows,
           const std::vector<Row>& rows_uniform, Parameterisation pm, int size, int samples) {
  TableSpec spec;
  spec.parameterisation = pm;
  spec.sizes.scattering_h = spec.sizes.scattering_s = spec.sizes.scattering_v = size;
  spec.sizes.transmittance_mu = std::clamp(2 * size, 64, 256);
  spec.sizes.transmittance_h = std::clamp(size / 2, 16, 64);
  spec.samples = samples;
  spec.transmittance_samples = std::clamp(samples, 32, 128);
  using clock = std::chrono::steady_clock;
  double best_t = 1e30, best_s = 1e30, best_cpu = 1e30;
  auto cpu_now = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  };
  TableSet set;
  int reps = size <= 32 ? 7 : (size <= 64 ? 3 : 1);
  for (int rep = 0; rep < reps; ++rep) {
    double c0 = cpu_now();
    auto t0 = clock::now();
    auto trans = build_transmittance(p, spec);
    auto t1 = clock::now();
    auto scat = build_scattering(p, spec, trans);
    auto t2 = clock::now();
    best_cpu = std::min(best_cpu, cpu_now() - c0);
    best_t = std::min(best_t, std::chrono::duration<double, std::milli>(t1 - t0).count());
    best_s = std::min(best_s, std::chrono::duration<double, std::milli>(t2 - t1).count());
    if (rep == 0) {
      set.params = p;
      set.spec = spec;
      set.transmittance = std::make_shared<const TransmittanceTable>(std::move(trans));
      set.scattering = std::make_shared<const ScatteringTable>(std::move(scat));
      set.phase = std::make_shared<const PhaseTable>(build_phase(p, spec));
    }
  }
  Evaluator ev(set);
  Errors e = errors_of(ev, rows), eu = errors_of(ev, rows_uniform);
  return {to_string(pm), size, samples, best_t, best_s, best_t + best_s, best_cpu, e.mean, e.p95,
          e.max, eu.mean};
}

}  // namespace

int main(int argc, char** argv) {
  fs::path out = "bench-out/atmosphere";
  std::string preset_name = "earth";
  int row_count = 1000;
  bool quick = false;
  int only_size = 0, only_samples = 0;  // --only SIZE SAMPLES: one configuration
  orrery::bench::exit_if_help(argc, argv,
                              "usage: bench_atmosphere_precompute [--out DIR] [--params PRESET] [--rows N] [--quick] [--only SIZE SAMPLES]");
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--params" && i + 1 < argc) preset_name = argv[++i];
    else if (a == "--rows" && i + 1 < argc) row_count = std::atoi(argv[++i]);
    else if (a == "--quick") quick = true;
    else if (a == "--only" && i + 2 < argc) {
      only_size = std::atoi(argv[++i]);
      only_samples = std::atoi(argv[++i]);
    }
    else {
      std::fprintf(stderr, "usage: %s [--out DIR] [--params PRESET] [--rows N] [--quick] [--only SIZE SAMPLES]\n", argv[0]);
      return 2;
    }
  }
  fs::create_directories(out);
  AtmosphereParameters p = preset(preset_name);
  std::fprintf(stderr, "reference rows: %d (%s), threads: %u\n", row_count, preset_name.c_str(),
               orrery::hardware_threads());
  auto rows = make_rows(p, row_count, 2.0);
  auto rows_uniform = make_rows(p, row_count, 1.0);

  // Every size at 16/32/64 samples per ray; the full sample sweep 16..1024 at 64^3 and up
  // to 256 at 128^3.
  std::vector<std::pair<int, int>> grid;
  std::vector<int> sizes = quick ? std::vector<int>{32, 64} : std::vector<int>{32, 64, 128, 256};
  auto add = [&](int size, int samples) {
    if (std::find(grid.begin(), grid.end(), std::make_pair(size, samples)) == grid.end())
      grid.push_back({size, samples});
  };
  for (int s : sizes)
    for (int n : {16, 32, 64}) add(s, n);
  if (!quick) {
    for (int n : {128, 256, 512, 1024}) add(64, n);
    for (int n : {128, 256}) add(128, n);
  }
  std::sort(grid.begin(), grid.end());
  if (only_size > 0) {
    grid = {{only_size, only_samples}};
    sizes = {only_size};
  }

  std::vector<Result> results;
  for (Parameterisation pm : {Parameterisation::paper, Parameterisation::improved}) {
    for (auto [size, samples] : grid) {
      Result r = run(p, rows, rows_uniform, pm, size, samples);
      std::fprintf(stderr, "%-8s %4d^3 %5d samples: %9.1f ms (T %.1f ms, CPU %.1f ms), mean err %.4f %%, p95 %.4f %%, uniform-h mean %.4f %%\n",
                   r.parameterisation.c_str(), r.size, r.samples, r.total_ms, r.transmittance_ms, r.cpu_ms,
                   100 * r.mean_err, 100 * r.p95_err, 100 * r.mean_err_uniform);
      results.push_back(r);
    }
  }

  {
    std::ofstream csv(out / "atmosphere_precompute.csv");
    csv << "parameterisation,size,samples,transmittance_ms,scattering_ms,total_ms,cpu_ms,mean_rel_err,"
           "p95_rel_err,max_rel_err,mean_rel_err_uniform_altitude\n";
    for (const auto& r : results) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "%s,%d,%d,%.3f,%.3f,%.3f,%.3f,%.6g,%.6g,%.6g,%.6g\n",
                    r.parameterisation.c_str(), r.size, r.samples, r.transmittance_ms,
                    r.scattering_ms, r.total_ms, r.cpu_ms, r.mean_err, r.p95_err, r.max_err,
                    r.mean_err_uniform);
      csv << buf;
    }
  }
  {
    std::ofstream md(out / "atmosphere_precompute.md");
    md << "| parameterisation | table | samples/ray | precompute wall ms (of it transmittance) | CPU ms | mean rel. err | "
          "p95 rel. err | max rel. err | mean rel. err, uniform altitude |\n"
          "|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : results) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "| %s | %d^3 | %d | %.1f (%.1f) | %.1f | %.3f %% | %.3f %% | %.2f %% | %.3f %% |\n",
                    r.parameterisation.c_str(), r.size, r.samples, r.total_ms, r.transmittance_ms, r.cpu_ms,
                    100 * r.mean_err, 100 * r.p95_err, 100 * r.max_err,
                    100 * r.mean_err_uniform);
      md << buf;
    }
  }
  {
    std::ofstream dat(out / "atmosphere_precompute.dat");
    for (const char* pm : {"paper", "improved"}) {
      for (int s : sizes) {
        dat << "# " << pm << " " << s << "\n";
        for (const auto& r : results)
          if (r.parameterisation == pm && r.size == s)
            dat << r.total_ms << " " << 100 * r.mean_err << " " << r.samples << "\n";
        dat << "\n\n";
      }
    }
    std::ofstream gp(out / "atmosphere_precompute.gp");
    gp << "set terminal pngcairo size 1000,650\n"
       << "set output '" << (out / "atmosphere_precompute.png").string() << "'\n"
       << "set logscale xy\nset grid\nset key outside right\n"
       << "set xlabel 'precompute time (ms, " << orrery::hardware_threads() << " threads)'\n"
       << "set ylabel 'mean relative error (%), daylight in-plane views'\n"
       << "set title 'Atmosphere tables: what accuracy costs in time (" << preset_name << ")'\n"
       << "plot ";
    int index = 0;
    bool first = true;
    for (const char* pm : {"paper", "improved"}) {
      for (int s : sizes) {
        if (!first) gp << ", ";
        first = false;
        gp << "'" << (out / "atmosphere_precompute.dat").string() << "' index " << index++
           << " using 1:2 with linespoints title '" << pm << " " << s << "^3'";
      }
    }
    gp << "\n";
  }
  std::string cmd = "gnuplot '" + (out / "atmosphere_precompute.gp").string() + "'";
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr, "gnuplot failed (PNG not written); CSV and Markdown are in %s\n",
                 out.string().c_str());
  std::printf("wrote %s/atmosphere_precompute.{csv,md,png}\n", out.string().c_str());
  return 0;
}
