// Property tables: validated writes with field, value, range and file:line; stale handles.
#include <gtest/gtest.h>

#include "orrery/core/components.h"
#include "orrery/scripting/script_host.h"

using namespace orrery;
using namespace orrery::scripting;

namespace {
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
struct PropertyTest : ::testing::Test {
  Engine engine;
  ScriptHost host{engine, [] {
                    HostOptions o;
                    o.print = [](std::string_view) {};
                    return o;
                  }()};
  void SetUp() override {
    ASSERT_TRUE(host.run_string("earth = orrery.planet('earth'); cam = orrery.camera{alt_m = 3000}").ok);
  }
  std::string error_of(const std::string& code) {
    RunResult r = host.run_string(code, "@scripts/mars.lua");
    EXPECT_FALSE(r.ok) << code;
    return r.error;
  }
};
}  // namespace

TEST_F(PropertyTest, ErrorsNameFieldValueRangeAndSource) {
  std::string e = error_of("\n\ncam.fov_deg = 200");
  EXPECT_TRUE(has(e, "camera.fov_deg = 200 is outside [0.01, 179] deg (scripts/mars.lua:3)")) << e;
  e = error_of("earth.atmosphere.mie.g = 1.2");
  EXPECT_TRUE(has(e, "atmosphere.mie.g = 1.2 is outside [-0.999, 0.999]")) << e;
  EXPECT_TRUE(has(e, "scripts/mars.lua:1")) << e;
  e = error_of("orrery.settings.exposure = 'bright'");
  EXPECT_TRUE(has(e, "settings.exposure = \"bright\" is a string")) << e;
  e = error_of("cam.lat_deg = 0/0");
  EXPECT_TRUE(has(e, "not finite")) << e;
  e = error_of("orrery.settings.table_size_h = 3.5");
  EXPECT_TRUE(has(e, "not an integer")) << e;
}

TEST_F(PropertyTest, WritesGoThroughTheRegistry) {
  Tick before = engine.registry().storage_changed_tick<Camera>();
  engine.registry().advance_tick();
  ASSERT_TRUE(host.run_string("cam.fov_deg = 40").ok);
  EXPECT_GT(engine.registry().storage_changed_tick<Camera>(), before);
  EXPECT_DOUBLE_EQ(engine.registry().get<Camera>(engine.settings().active_camera).fov_y_deg, 40);
  ASSERT_TRUE(host.run_string("orrery.settings.exposure = 2.5").ok);
  EXPECT_DOUBLE_EQ(engine.settings().exposure, 2.5);
}

TEST_F(PropertyTest, StaleHandlesRaise) {
  ASSERT_TRUE(host.run_string("old = orrery.camera{alt_m = 1e6}; old:destroy(); new = orrery.camera{alt_m = 2e6}").ok);
  std::string e = error_of("return old.alt_m");
  EXPECT_TRUE(has(e, "stale")) << e;
  EXPECT_TRUE(host.run_string("assert(math.abs(new.alt_m - 2e6) < 1e-3)").ok);
  e = error_of("earth:destroy(); return earth.atmosphere.mie.g");
  EXPECT_TRUE(has(e, "stale")) << e;
}

TEST_F(PropertyTest, BadInputNeverCrashes) {
  for (const char* code : {"orrery.camera(5)", "orrery.camera{position = {1, 2}}", "orrery.camera{position = {0, 0, 0}}",
                           "orrery.sun{direction = {0, 0, 0}}", "orrery.sun{direction = 'up'}",
                           "orrery.planet{name = 5}", "orrery.step(-1)", "orrery.step(1/0)",
                           "orrery.render('x')", "cam:set{nope = 1}", "cam:set(5)", "orrery.preset(nil)",
                           "earth.atmosphere = 5", "earth.atmosphere = {bottom_radius_m = {}}",
                           "earth.atmosphere.mie = {g = 'x'}", "earth.atmosphere.rayleigh.scattering = {1, 2}",
                           "orrery.path({})", "orrery.path({{t = 1}, {t = 0}})",
                           "wait(0/0)", "orrery.spawn(5)", "cam.look_at = cam.position"}) {
    RunResult r = host.run_string(code);
    EXPECT_FALSE(r.ok) << code;
  }
  EXPECT_TRUE(host.run_string("assert(cam.alt_m == cam.alt_m)").ok);
  EXPECT_TRUE(host.run_string("help(setmetatable({}, {__index = error})); help(print); help(nil)").ok);
}
