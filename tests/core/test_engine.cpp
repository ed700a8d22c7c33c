#include "orrery/core/engine.h"

#include <gtest/gtest.h>

#include "orrery/core/geo.h"
#include "orrery/core/hash.h"
#include "orrery/core/parallel.h"

using namespace orrery;

TEST(Engine, TwoEnginesAreIndependent) {
  Engine a, b;
  Entity ea = a.registry().create();
  a.registry().emplace<Planet>(ea, Planet{"earth", "earth", 6371e3});
  EXPECT_EQ(b.registry().count<Planet>(), 0u);
  a.patch_settings([](SceneSettings& s) { s.exposure = 3; });
  EXPECT_EQ(b.settings().exposure, SceneSettings{}.exposure);
  a.update(1.0);
  EXPECT_EQ(a.frame_index(), 1u);
  EXPECT_EQ(b.frame_index(), 0u);
  EXPECT_DOUBLE_EQ(a.sim_time_s(), 1.0);
}

TEST(Engine, LoggerCallbackAndFatal) {
  Engine e;
  std::vector<std::string> seen;
  e.logger().set_sink([&](LogLevel, std::string_view m) { seen.emplace_back(m); });
  e.logger().info("hello");
  e.logger().debug("hidden");  // below the default minimum level
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0], "hello");
  std::string fatal;
  e.logger().set_fatal_handler([&](std::string_view m) { fatal = m; });
  EXPECT_THROW(e.logger().fatal("boom"), ContractError);
  EXPECT_EQ(fatal, "boom");
}

TEST(Engine, StatsRecordSystems) {
  Engine e;
  e.schedule().add("a", nullptr, [](SystemContext& ctx) { ctx.stats.add("things", 3); });
  const FrameStats& s = e.update(0.5);
  EXPECT_TRUE(s.ran("a"));
  EXPECT_EQ(s.counter("things"), 3);
  EXPECT_GE(s.frame_ms, 0.0);
  EXPECT_TRUE(e.last_stats().ran("a"));
}

TEST(Engine, ServicesAreOwnedPerEngine) {
  struct Counter {
    int n = 0;
  };
  Engine a, b;
  a.service<Counter>().n = 5;
  EXPECT_EQ(b.service<Counter>().n, 0);
  EXPECT_EQ(a.service<Counter>().n, 5);
  EXPECT_EQ(b.try_service<double>(), nullptr);
}

TEST(Hash, StableAndSensitive) {
  auto h1 = Hasher().value(1.0).str("earth").digest();
  auto h2 = Hasher().value(1.0).str("earth").digest();
  auto h3 = Hasher().value(1.0000001).str("earth").digest();
  EXPECT_EQ(h1, h2);
  EXPECT_NE(h1, h3);
  EXPECT_EQ(Hasher().value(0.0).digest(), Hasher().value(-0.0).digest());
}

TEST(Parallel, CoversEveryIndexOnce) {
  std::vector<int> hits(1000, 0);
  parallel_for(hits.size(), 4, [&](std::size_t i) { hits[i] += 1; });
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_THROW(parallel_for(10, 2, [](std::size_t i) { if (i == 5) throw Error("x"); }), Error);
}

TEST(Geo, FrameConventions) {
  using namespace geo;
  glm::dvec3 p = unit_from_lat_lon(0, 0);
  EXPECT_NEAR(p.x, 1, 1e-15);
  glm::dvec3 q = unit_from_lat_lon(0, deg_to_rad(90));
  EXPECT_NEAR(q.y, 1, 1e-15);
  glm::dvec3 n = unit_from_lat_lon(deg_to_rad(90), 0);
  EXPECT_NEAR(n.z, 1, 1e-15);
  // Heading 90 is east, pitch 90 is zenith.
  glm::dvec3 at = position_from_lat_lon_alt(0, 0, 0, 6371e3);
  glm::dvec3 east = direction_from_heading_pitch(at, deg_to_rad(90), 0);
  EXPECT_NEAR(east.y, 1, 1e-12);
  glm::dvec3 up = direction_from_heading_pitch(at, 0, deg_to_rad(90));
  EXPECT_NEAR(up.x, 1, 1e-12);
  auto lla = lat_lon_alt_from_position(position_from_lat_lon_alt(0.5, -2.0, 1234.0, 6371e3), 6371e3);
  EXPECT_NEAR(lla.lat_rad, 0.5, 1e-12);
  EXPECT_NEAR(lla.lon_rad, -2.0, 1e-12);
  EXPECT_NEAR(lla.alt_m, 1234.0, 1e-6);
  // Camera looks along -Z of its rotation.
  glm::dquat r = look_rotation(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1));
  glm::dvec3 fwd = r * glm::dvec3(0, 0, -1);
  EXPECT_NEAR(fwd.x, 1, 1e-12);
  glm::dvec3 camup = r * glm::dvec3(0, 1, 0);
  EXPECT_NEAR(camup.z, 1, 1e-12);
}

TEST(Geo, SunFromDateAndTime) {
  using namespace geo;
  // Equinox noon at longitude 0: the sun is overhead at (0, 0).
  glm::dvec3 s = sun_direction_at(80, 12);
  EXPECT_NEAR(s.x, 1, 1e-9);
  // June solstice noon: declination +23.44 degrees.
  glm::dvec3 j = sun_direction_at(80 + 365.2422 / 4, 12);
  EXPECT_NEAR(rad_to_deg(std::asin(j.z)), 23.44, 1e-6);
  // 18 h UTC: the sub-solar point is at 90 W.
  glm::dvec3 e = sun_direction_at(80, 18);
  EXPECT_NEAR(e.y, -1, 1e-9);
}
