// Cost of one height sample and its parts (issue 5: node creation is ~12 of these a node).
//   bench_height_samples [samples]
// Earth (ETOPO5 from the data path): the DEM's bicubic sample with derivatives, one noise
// octave, and a whole height at a lattice point born at level 20 (about 14 octaves).
// Single thread; the points move slowly, as a node's stencil does.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "../bench_help.h"
#include "orrery/core/data_path.h"
#include "orrery/terrain/planet_terrain.h"

using namespace orrery;
using namespace orrery::terrain;

int main(int argc, char** argv) {
  static const char* usage = "usage: bench_height_samples [samples] (1000..100000000, default 2000000)";
  orrery::bench::exit_if_help(argc, argv, usage);
  long samples = 2000000;
  if (argc > 2 || (argc == 2 && !orrery::bench::parse_int(argv[1], 1000, 100000000, samples))) {
    std::fprintf(stderr, "bench_height_samples: bad arguments\n%s\n", usage);
    return 2;
  }
  try {
    const int n = static_cast<int>(samples);
    DataPath dp;
    TerrainSources src;
    src.planet = "earth";
    src.require_data = true;
    PlanetTerrain pt = load_planet_terrain(src, {24, 12}, dp);
    const HeightField& hf = *pt.height;
    const GeoGrid* g = hf.grid();
    double acc = 0;  // keeps the loops from being optimised away (printed)
    using clock = std::chrono::steady_clock;
    auto t0 = clock::now();
    for (int i = 0; i < n; ++i) {
      double dc, dr;
      acc += g->sample(46.0 + i * 1e-7, 7.0 + i * 1.3e-7, dc, dr);
    }
    auto t1 = clock::now();
    for (int i = 0; i < n; ++i) acc += hf.noise(15, 1000.5 + i * 0.37, 2000.25 + i * 0.11);
    auto t2 = clock::now();
    const std::int64_t gi = (std::int64_t(13) << 21) + 12345, gj = (std::int64_t(3) << 21) + 777;
    for (int i = 0; i < n; ++i) acc += hf.height_at_lattice(gi + 2 * i + 1, gj + 2 * (i % 1000) + 1, 21);
    auto t3 = clock::now();
    auto ns = [&](clock::time_point a, clock::time_point b) {
      return std::chrono::duration<double, std::nano>(b - a).count() / n;
    };
    std::printf("%s\n%d samples each: DEM bicubic %.1f ns, one noise octave %.1f ns, height at a level-20 "
                "lattice point %.1f ns (checksum %.6g)\n",
                pt.elevation_source.c_str(), n, ns(t0, t1), ns(t1, t2), ns(t2, t3), acc);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_height_samples: %s\n", e.what());
    return 1;
  }
}
