#include "orrery/terrain/elevation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "orrery/core/data_path.h"
#include "orrery/core/error.h"
#include "orrery/core/image.h"
#include "orrery/terrain/planet_terrain.h"
#include "orrery/terrain/albedo.h"
#include "test_util.h"

using namespace orrery;
using namespace orrery::terrain;
namespace fs = std::filesystem;

namespace {
// A 16-bit grey PNG with stored (uncompressed) deflate blocks: enough to write a DEM in a
// test without an encoder (stb writes 8-bit only).
std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t c = 0) {
  c = ~c;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}
void put32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<std::uint8_t>(x >> s));
}
void chunk(std::vector<std::uint8_t>& png, const char* type, const std::vector<std::uint8_t>& data) {
  put32(png, static_cast<std::uint32_t>(data.size()));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  png.insert(png.end(), body.begin(), body.end());
  put32(png, crc32(body.data(), body.size()));
}
void write_png16_stored(const fs::path& path, int w, int h, const std::vector<std::uint16_t>& values) {
  std::vector<std::uint8_t> raw;
  for (int j = 0; j < h; ++j) {
    raw.push_back(0);  // filter: none
    for (int i = 0; i < w; ++i) {
      std::uint16_t v = values[static_cast<std::size_t>(j) * w + i];
      raw.push_back(static_cast<std::uint8_t>(v >> 8));
      raw.push_back(static_cast<std::uint8_t>(v & 0xff));
    }
  }
  std::vector<std::uint8_t> z{0x78, 0x01};
  for (std::size_t at = 0; at < raw.size() || at == 0;) {
    std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    bool last = at + n == raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(n & 0xff));
    z.push_back(static_cast<std::uint8_t>(n >> 8));
    z.push_back(static_cast<std::uint8_t>(~n & 0xff));
    z.push_back(static_cast<std::uint8_t>((~n >> 8) & 0xff));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(at), raw.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
    if (last) break;
  }
  std::uint32_t a = 1, b = 0;  // Adler-32 of the raw bytes
  for (std::uint8_t c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put32(z, (b << 16) | a);
  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(w));
  put32(ihdr, static_cast<std::uint32_t>(h));
  ihdr.insert(ihdr.end(), {16, 0, 0, 0, 0});  // 16-bit grey, deflate, no filter, no interlace
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", {});
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
}
}  // namespace

TEST(Elevation, EarthDataIsFoundAndNodeRegistered) {
  DataPath dp;
  auto cdf = dp.find("/usr/share/ferret-vis/data/etopo5.cdf");
  ASSERT_TRUE(cdf) << "ETOPO5 netCDF missing (install ferret-datasets)";
  GeoGrid g = load_etopo5_netcdf(*cdf);
  EXPECT_EQ(g.width, 4320);
  EXPECT_EQ(g.height, 2161);
  EXPECT_NEAR(g.min_m, -10376, 1);
  EXPECT_NEAR(g.max_m, 7833, 1);
  // Node registration: the North Pole row is exact and single-valued.
  EXPECT_NEAR(g.sample(90, 12), -4290, 1);
  EXPECT_NEAR(g.sample(90, -170), -4290, 1);
  // A node-registered PNG made from the netCDF as earth_elevation.png was (north up, left
  // edge -180, metres + 32768), every 4th node (20'): the same values at the same nodes.
  fs::path d = terrain_temp_dir("etopo_png");
  const int step = 4, w = g.width / step, h = w / 2;
  std::vector<std::uint16_t> values(static_cast<std::size_t>(w) * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      double lat = 90.0 - j * step / 12.0, lon = -180.0 + i * step / 12.0;
      values[static_cast<std::size_t>(j) * w + i] = static_cast<std::uint16_t>(std::lround(g.sample(lat, lon) + 32768));
    }
  write_png16_stored(d / "etopo20.png", w, h, values);
  GeoGrid p = load_png_dem(d / "etopo20.png", 1, -32768, Registration::node);
  EXPECT_NEAR(p.lon_first_deg, -180.0, 1e-12);
  EXPECT_NEAR(p.lat_first_deg, 90.0, 1e-12);
  for (double lat : {36.333333333333, -10.0, 60.0, -50.0}) {
    for (double lon : {75.0, -120.0, 0.0, 179.666666666667}) EXPECT_NEAR(p.sample(lat, lon), g.sample(lat, lon), 0.51);
  }
  EXPECT_NEAR(p.sample(90, 33), -4290, 1);  // the North Pole row
  fs::remove_all(d);
}

TEST(Elevation, PdsStartsAtZeroEastAndPngAtMinus180) {
  fs::path d = terrain_temp_dir("pds");
  // 16 x 8 MEGDR-like image: value = column index * 100 (big-endian int16). (Rows
  // poleward of 60 degrees are filtered along themselves; the equator's bicubic
  // neighbourhood, rows at +-11.25 and +-33.75 degrees, is not.)
  std::vector<std::uint8_t> bytes;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 16; ++i) {
      std::int16_t v = static_cast<std::int16_t>(i * 100);
      bytes.push_back(static_cast<std::uint8_t>((v >> 8) & 0xff));
      bytes.push_back(static_cast<std::uint8_t>(v & 0xff));
    }
  std::ofstream(d / "t.img", std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  GeoGrid g = load_pds_img(d / "t.img");
  // Column 0's centre is at 11.25 deg E (cell registered, 22.5 deg columns from 0 E).
  EXPECT_NEAR(g.sample(0, 11.25), 0, 1e-9);
  EXPECT_NEAR(g.sample(0, 11.25 + 22.5 * 3), 300, 1e-9);
  EXPECT_NEAR(g.sample(0, -180 + 11.25), 800, 1e-9);  // 180 E = column 8
  // Truncated: a clear error.
  bytes.resize(bytes.size() - 3);
  std::ofstream(d / "bad.img", std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  try {
    load_pds_img(d / "bad.img");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.img"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("W = 2H"), std::string::npos);
  }
  fs::remove_all(d);
}

TEST(Elevation, MarsCellRegistrationAndPoles) {
  DataPath dp;
  auto png = dp.find("mars_elevation.png");
  ASSERT_TRUE(png) << "mars_elevation.png missing from " << dp.describe();
  GeoGrid g = load_png_dem(*png, 1, -32768, Registration::cell);
  EXPECT_NEAR(g.lon_first_deg, -179.875, 1e-12);
  EXPECT_NEAR(g.lat_first_deg, 89.875, 1e-12);
  // Pixel centres reproduce the stored values exactly; the pole is one value.
  EXPECT_NEAR(g.sample(89.875, -179.875), g.at(0, 0), 1e-3);
  EXPECT_NEAR(g.sample(90, 0), g.sample(90, 123), 1e-9);
  EXPECT_GT(g.sample(18.4, -133.8), 18000);   // Olympus Mons
  EXPECT_LT(g.sample(-42.0, 70.0), -6000);    // Hellas
}

// A flat 100 m DEM of 8 x 4 samples with Earth's radius: the detail alone varies.
static HeightField flat_height_field() {
  auto grid = std::make_shared<GeoGrid>();
  grid->width = 8;
  grid->height = 4;
  grid->dlon_deg = 45;
  grid->dlat_deg = -45;
  grid->lon_first_deg = -157.5;
  grid->lat_first_deg = 67.5;
  grid->values_m.assign(32, 100.0f);
  grid->finish();
  return HeightField(grid, 6371e3, false, {}, {}, "test");
}

TEST(Elevation, DetailIsDeterministicAndVanishesOnItsLattice) {
  HeightField hf = flat_height_field();
  const int L = 12;
  // A point born at level k sees octaves <= k only: evaluating more octaves there
  // changes nothing (gradient noise is zero on its own lattice).
  std::int64_t gi = 3 << 9, gj = 5 << 9;  // born at level 2
  double lat = 90 - gj * (180.0 / (12 << L)), lon = -180 + gi * (360.0 / (24 << L));
  EXPECT_NEAR(hf.height_at_lattice(gi, gj, L), hf.height_m(lat, lon, 40), 1e-6);
  EXPECT_EQ(hf.height_at_lattice(gi, gj, L), hf.height_at_lattice(gi, gj, L));
}

// The detail's four-octaves-at-once path (AVX2 where the CPU has it) is the one-at-a-time
// noise to the bit: over the planet, at the seam and the poles, for every octave range a
// lattice point can have; a mutation of its hash, fade or order fails it.
TEST(Elevation, FourOctavesAtOnceAreTheScalarNoise) {
  HeightField hf = flat_height_field();
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  auto uniform = [&] {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    return static_cast<double>(x >> 11) * 0x1.0p-53;
  };
  int compared = 0, differing = 0;
  for (int n = 0; n < 20000; ++n) {
    double u0 = uniform() * 24.0, v0 = uniform() * 12.0;
    if (n % 10 == 0) u0 = (n % 20 == 0) ? 0.0 : std::nextafter(24.0, 0.0);  // the seam
    if (n % 15 == 0) v0 = (n % 30 == 0) ? 0.0 : 12.0;                       // the poles
    const int from = static_cast<int>(uniform() * 12), to = from + static_cast<int>(uniform() * 26);
    double r4 = 0, r1 = 0;
    const double h4 = hf.detail_m_by(u0, v0, from, to, r4, true), h1 = hf.detail_m_by(u0, v0, from, to, r1, false);
    ++compared;
    if (std::memcmp(&h4, &h1, sizeof h4) != 0 || std::memcmp(&r4, &r1, sizeof r4) != 0) {
      if (++differing <= 5)
        ADD_FAILURE() << "u0 " << u0 << " v0 " << v0 << " octaves " << from << ".." << to << ": " << h4 << " vs " << h1
                      << ", ridged " << r4 << " vs " << r1;
    }
  }
  EXPECT_EQ(differing, 0) << "of " << compared;
  // And the paths are not both zero: the detail is there.
  double r = 0;
  EXPECT_NE(hf.detail_m_by(3.3, 4.4, 0, 20, r, true), 0.0);
}

TEST(Elevation, BadDemFilesGiveClearErrors) {
  fs::path d = terrain_temp_dir("bad");
  std::ofstream(d / "not.png") << "this is not a png";
  EXPECT_THROW(load_png_dem(d / "not.png"), Error);
  Image8 rgb;
  rgb.width = 8;
  rgb.height = 4;
  rgb.channels = 3;
  rgb.data.assign(8 * 4 * 3, 7);
  write_png(d / "rgb.png", rgb);
  try {
    load_png_dem(d / "rgb.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("16-bit"), std::string::npos) << e.what();
  }
  EXPECT_THROW(registration_from_string("corner"), Error);
  fs::remove_all(d);
}

TEST(Elevation, ProceduralFallbackSaysSo) {
  DataPath dp;  // "venus" has no data: a procedural planet
  TerrainSources s;
  s.planet = "venus";
  PlanetTerrain pt = load_planet_terrain(s, {}, dp);
  EXPECT_NE(pt.elevation_source.find("procedural"), std::string::npos);
  double h = pt.height->height_m(10, 20, 12);
  EXPECT_TRUE(std::isfinite(h));
  s.require_data = true;
  EXPECT_THROW(load_planet_terrain(s, {}, dp), Error);
}

// The procedural fallback once summed 2-D gradient noise on the lat/lon lattice: every
// octave vanished on the coarse lattice's nodes, so from orbit the planet showed a grid of
// diamonds at -900 m. Now the nodes are as varied as any other point, the seam and the
// poles are continuous, and about a third of the surface is land.
TEST(Elevation, ProceduralFallbackHasNoLatticeArtefacts) {
  DataPath dp;
  TerrainSources s;
  s.planet = "venus";
  PlanetTerrain pt = load_planet_terrain(s, {}, dp);
  const HeightField& hf = *pt.height;
  ASSERT_EQ(hf.grid(), nullptr);
  auto spread = [](const std::vector<double>& v) {
    double m = 0, q = 0;
    for (double x : v) m += x;
    m /= v.size();
    for (double x : v) q += (x - m) * (x - m);
    return std::sqrt(q / v.size());
  };
  std::vector<double> nodes, any;
  int land = 0;
  // Nodes of lattice levels 0 and 1 (15 and 7.5 degrees) within 75 degrees of the equator.
  for (double lat = -75; lat <= 75; lat += 7.5)
    for (double lon = -180; lon < 180; lon += 7.5) nodes.push_back(hf.base_m(lat, lon));
  std::uint32_t r = 12345;
  auto uniform = [&] { return (r = r * 1664525u + 1013904223u) / 4294967296.0; };
  for (int i = 0; i < 4000; ++i) {
    double lat = std::asin(2 * uniform() - 1) * 180 / 3.14159265358979, lon = 360 * uniform() - 180;
    double h = hf.base_m(lat, lon);
    any.push_back(h);
    land += h > 0;
  }
  double ns = spread(nodes), as = spread(any);
  EXPECT_GT(as, 500.0);
  EXPECT_GT(ns, 0.6 * as) << "lattice nodes are special: " << ns << " vs " << as;
  EXPECT_LT(ns, 1.6 * as);
  EXPECT_GT(land, 4000 * 0.2);
  EXPECT_LT(land, 4000 * 0.5);
  for (double lat : {-60.0, 0.0, 33.0}) EXPECT_NEAR(hf.base_m(lat, -180), hf.base_m(lat, 180), 1e-6);
  EXPECT_NEAR(hf.base_m(90, 0), hf.base_m(90, 123), 1e-6);
  EXPECT_NEAR(hf.base_m(-90, -40), hf.base_m(-90, 170), 1e-6);
  // Smooth: neighbours 0.01 degrees apart differ by little.
  for (double lat : {-15.0, 0.0, 7.5, 45.0}) EXPECT_LT(std::abs(hf.base_m(lat, 30) - hf.base_m(lat, 30.01)), 60.0);
  ASSERT_EQ(pt.fallbacks.size(), 1u);
  EXPECT_NE(pt.fallbacks[0].find("venus: no elevation data"), std::string::npos) << pt.fallbacks[0];
  EXPECT_NE(pt.fallbacks[0].find("procedural"), std::string::npos) << pt.fallbacks[0];
}

TEST(Elevation, MarsShippedDataIsUsedWithoutFallback) {
  DataPath dp;
  TerrainSources s;
  s.planet = "mars";
  PlanetTerrain pt = load_planet_terrain(s, {}, dp);
  EXPECT_TRUE(pt.fallbacks.empty()) << pt.fallbacks.front();
  EXPECT_NE(pt.elevation_source.find("MOLA"), std::string::npos) << pt.elevation_source;
  EXPECT_NE(describe_sources("mars", pt).find("mars_albedo.png"), std::string::npos) << describe_sources("mars", pt);
  // Valles Marineris: the canyon floor (-8 deg, -72 deg) lies kilometres below its rim.
  EXPECT_LT(pt.height->base_m(-8.0, -72.0) + 3000, pt.height->base_m(-2.0, -72.0));
}

TEST(Elevation, EarthHasNightLightsAndSaysWhichDataItUsed) {
  DataPath dp;
  TerrainSources s;
  s.require_data = true;
  PlanetTerrain pt = load_planet_terrain(s, {}, dp);
  EXPECT_NE(pt.elevation_source.find("ETOPO5"), std::string::npos) << pt.elevation_source;
  ASSERT_TRUE(pt.night_lights) << "xplanet's night.jpg missing";
  ASSERT_TRUE(pt.albedo->has_image());
  // Blue Marble: the Sahara (lat 23, lon 10) is brighter than the Atlantic (lat 0, lon -30),
  // which also checks the map's left edge is at -180.
  glm::vec3 sahara = pt.albedo->sample(23, 10, 500, 0), ocean = pt.albedo->sample(0, -30, -4000, 0);
  EXPECT_GT(sahara.r, 3 * ocean.r);
  glm::vec3 lights = pt.night_lights->sample(40.7, -74.0, 0, 0), dark = pt.night_lights->sample(-40, -120, 0, 0);
  EXPECT_GT(lights.r + lights.g, dark.r + dark.g);  // New York vs the South Pacific
}

// Polar rows hold more samples than their latitude spacing resolves (dlon cos(lat) < dlat):
// finish() box-filters them along the row to the row spacing, keeping each row's mean (and
// so the pole value); rows within 60 degrees of the equator are untouched.
TEST(Elevation, PolarRowsAreFilteredToTheRowSpacing) {
  GeoGrid g;
  g.width = 360;
  g.height = 180;
  g.lon_first_deg = -179.5;
  g.lat_first_deg = 89.5;
  g.dlon_deg = 1;
  g.dlat_deg = -1;
  g.values_m.resize(static_cast<std::size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) g.values_m[static_cast<std::size_t>(j) * g.width + i] = (i % 2) ? 100.0f : -100.0f;
  std::vector<float> before = g.values_m;
  g.finish();
  auto row_stats = [&](int j, double& mean, double& spread) {
    double lo = 1e30, hi = -1e30, sum = 0;
    for (int i = 0; i < g.width; ++i) {
      double v = g.at(i, j);
      lo = std::min(lo, v), hi = std::max(hi, v), sum += v;
    }
    mean = sum / g.width;
    spread = hi - lo;
  };
  double mean, spread;
  row_stats(90, mean, spread);  // the equator: untouched
  EXPECT_EQ(spread, 200.0);
  row_stats(20, mean, spread);  // 69.5 N: 2.9 columns per row spacing -> a 3-wide box
  EXPECT_NEAR(mean, 0.0, 1e-3);
  EXPECT_LT(spread, 70.0);
  row_stats(0, mean, spread);  // 89.5 N: 115 columns per row spacing
  EXPECT_NEAR(mean, 0.0, 1e-3);
  EXPECT_LT(spread, 2.0);
  EXPECT_NEAR(g.pole_first_m, 0.0, 1e-3);
  for (int j = 31; j < 149; ++j)  // |lat| < 59.5: identical
    for (int i = 0; i < g.width; ++i) ASSERT_EQ(g.at(i, j), before[static_cast<std::size_t>(j) * g.width + i]);
}

// Found by fuzz_dem_pds: label fields are bounded before they are multiplied (a huge
// RECORD_BYTES made the image offset wrap around, and the read ran before the buffer).
TEST(Elevation, PdsLabelFieldsAreBoundedBeforeUse) {
  fs::path d = terrain_temp_dir("pds_label");
  std::string raw(8 * 4 * 2, '\0');
  auto expect_error = [&](const std::string& label, const char* what) {
    std::string text = label;
    text.resize(128, ' ');
    text += raw;
    std::ofstream(d / "l.img", std::ios::binary).write(text.data(), static_cast<std::streamsize>(text.size()));
    try {
      load_pds_img(d / "l.img");
      ADD_FAILURE() << what << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("l.img"), std::string::npos) << what << ": " << e.what();
    }
  };
  const std::string head = "PDS_VERSION_ID = PDS3\r\n";
  expect_error(head + "RECORD_BYTES = 325555555555555555555555555555555\r\n^IMAGE = 9\r\nLINES = 4\r\nLINE_SAMPLES = 8\r\n",
               "a saturated RECORD_BYTES");
  expect_error(head + "RECORD_BYTES = 16\r\n^IMAGE = 9223372036854775807\r\nLINES = 4\r\nLINE_SAMPLES = 8\r\n",
               "a huge ^IMAGE");
  expect_error(head + "RECORD_BYTES = 16\r\n^IMAGE = 9\r\nLINES = 4294967300\r\nLINE_SAMPLES = 8589934600\r\n",
               "sizes past int");
  expect_error(head + "RECORD_BYTES = 16\r\n^IMAGE = 9\r\nLINES = 1\r\nLINE_SAMPLES = 2\r\n", "one row");
  // The same label with sane fields loads.
  std::string good = head + "RECORD_BYTES = 16\r\n^IMAGE = 9\r\nLINES = 4\r\nLINE_SAMPLES = 8\r\n";
  good.resize(128, ' ');
  good += raw;
  std::ofstream(d / "ok.img", std::ios::binary).write(good.data(), static_cast<std::streamsize>(good.size()));
  EXPECT_EQ(load_pds_img(d / "ok.img").width, 8);
  fs::remove_all(d);
}
