#pragma once
// The rows on which the lut method's multiple scattering is held against the Monte Carlo
// reference (bench_lut_accuracy, bench_lut_multiple): per planet, four classes (noon, low
// sun, twilight, space) of random views, seeded by planet and class name, so both benches
// and every run draw the same rows.
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "orrery/atmosphere/parameters.h"

namespace orrery::atmosphere::bench {

struct MultipleClass {
  const char* name;
  double sun_lo_deg, sun_hi_deg;  // the sun's elevation
  double alt_lo_m, alt_hi_m;      // the viewer's altitude (above the top: from space, looking down)
};
struct MultipleRow {
  double h_m, r_m, mu, mu_s, nu;
};

inline std::vector<MultipleClass> multiple_classes(const AtmosphereParameters& p) {
  const double thick = p.top_radius_m - p.bottom_radius_m;
  return {{"noon", 45, 90, 10, 10e3}, {"low sun", 0, 6, 10, 10e3}, {"twilight", -10, 0, 10, 20e3},
          {"space", 10, 90, thick + 1e5, thick + 2e6}};
}

inline std::vector<MultipleRow> multiple_rows(const AtmosphereParameters& p, const std::string& planet,
                                              const MultipleClass& c, int n) {
  const double pi = 3.14159265358979, thick = p.top_radius_m - p.bottom_radius_m;
  std::mt19937_64 rng(std::hash<std::string>{}(planet + c.name));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<MultipleRow> rows;
  for (int i = 0; i < n; ++i) {
    MultipleRow w;
    w.h_m = c.alt_lo_m + (c.alt_hi_m - c.alt_lo_m) * u01(rng);
    w.r_m = p.bottom_radius_m + w.h_m;
    w.mu = c.alt_lo_m > thick ? -1.0 + 0.3 * u01(rng) : -0.1 + 1.1 * u01(rng);
    w.mu_s = std::sin((c.sun_lo_deg + (c.sun_hi_deg - c.sun_lo_deg) * u01(rng)) * pi / 180.0);
    w.nu = w.mu * w.mu_s + std::sqrt(std::max(0.0, (1 - w.mu * w.mu) * (1 - w.mu_s * w.mu_s))) * std::cos(pi * u01(rng));
    rows.push_back(w);
  }
  return rows;
}

}  // namespace orrery::atmosphere::bench
