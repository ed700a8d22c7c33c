#include "orrery/terrain/elevation.h"

#include <gtest/gtest.h>

#include <cmath>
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
  auto png = dp.find("earth_elevation.png");
  ASSERT_TRUE(png) << "earth_elevation.png missing from the data path " << dp.describe();
  GeoGrid p = load_png_dem(*png, 1, -32768, Registration::node);
  // The PNG is the netCDF flipped and rolled: same values at the same nodes.
  for (double lat : {36.333333333333, -10.0, 60.5}) {
    for (double lon : {75.083333333333, -120.0, 0.0}) EXPECT_NEAR(p.sample(lat, lon), g.sample(lat, lon), 0.51);
  }
  EXPECT_NEAR(p.sample(36.33333333333, 75.083333333333), 7833, 1);  // Karakoram node
}

TEST(Elevation, PdsStartsAtZeroEastAndPngAtMinus180) {
  fs::path d = terrain_temp_dir("pds");
  // 8 x 4 MEGDR-like image: value = column index * 100 (big-endian int16).
  std::vector<std::uint8_t> bytes;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 8; ++i) {
      std::int16_t v = static_cast<std::int16_t>(i * 100);
      bytes.push_back(static_cast<std::uint8_t>((v >> 8) & 0xff));
      bytes.push_back(static_cast<std::uint8_t>(v & 0xff));
    }
  std::ofstream(d / "t.img", std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  GeoGrid g = load_pds_img(d / "t.img");
  // Column 0's centre is at 22.5 deg E (cell registered, 45 deg columns from 0 E).
  EXPECT_NEAR(g.sample(0, 22.5), 0, 1e-9);
  EXPECT_NEAR(g.sample(0, 22.5 + 45 * 3), 300, 1e-9);
  EXPECT_NEAR(g.sample(0, -180 + 22.5), 400, 1e-9);  // 180 E = column 4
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

TEST(Elevation, DetailIsDeterministicAndVanishesOnItsLattice) {
  auto grid = std::make_shared<GeoGrid>();
  grid->width = 8;
  grid->height = 4;
  grid->dlon_deg = 45;
  grid->dlat_deg = -45;
  grid->lon_first_deg = -157.5;
  grid->lat_first_deg = 67.5;
  grid->values_m.assign(32, 100.0f);
  grid->finish();
  HeightField hf(grid, 6371e3, false, {}, {}, "test");
  const int L = 12;
  // A point born at level k sees octaves <= k only: evaluating more octaves there
  // changes nothing (gradient noise is zero on its own lattice).
  std::int64_t gi = 3 << 9, gj = 5 << 9;  // born at level 2
  double lat = 90 - gj * (180.0 / (12 << L)), lon = -180 + gi * (360.0 / (24 << L));
  EXPECT_NEAR(hf.height_at_lattice(gi, gj, L), hf.height_m(lat, lon, 40), 1e-6);
  EXPECT_EQ(hf.height_at_lattice(gi, gj, L), hf.height_at_lattice(gi, gj, L));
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
