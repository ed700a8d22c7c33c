#include <gtest/gtest.h>

#include "viewer/camera_controller.h"

using namespace orrery;
using viewer::CameraController;
using viewer::CameraInput;

TEST(CameraController, WheelZoomsByHeightAndNeverEntersTheGround) {
  CameraController c({10, 20, 1000, 0, 0, 60});
  c.set_ground_height([](double, double) { return 800.0; });
  CameraInput in;
  in.wheel = 1;
  c.update(in, 0.016, 600, 6360e3);
  EXPECT_NEAR(c.pose().alt_m, 800 + 200 * 0.9, 1e-9);  // 10 % of the height above ground
  in.wheel = 200;
  c.update(in, 0.016, 600, 6360e3);
  EXPECT_GE(c.pose().alt_m, 800 + c.clearance_m);
  c.go_to(0, 0, -5000);  // below the terrain: clamped above it
  EXPECT_GE(c.pose().alt_m, 800 + c.clearance_m);
}

TEST(CameraController, FreeFlightSpeedScalesWithAltitude) {
  for (double alt : {2.0, 1e8}) {
    CameraController c({0, 0, alt, 90, 0, 60});
    c.set_mode(viewer::CameraMode::free_flight);
    CameraInput in;
    in.up = 1;  // climb for one second
    c.update(in, 1.0, 600, 6360e3);
    EXPECT_NEAR(c.pose().alt_m / alt, 2.0, 0.05) << alt;  // speed = height per second
    EXPECT_TRUE(std::isfinite(c.pose().lat_deg));
  }
}

TEST(CameraController, OrbitDragMovesTheGroundPoint) {
  CameraController c({0, 0, 1e6, 0, -90, 60});
  CameraInput in;
  in.drag_dy = 100;  // drag down: the camera moves forward (north at heading 0)
  c.update(in, 0.016, 600, 6360e3);
  EXPECT_GT(c.pose().lat_deg, 0.0);
  EXPECT_NEAR(c.pose().lon_deg, 0.0, 1e-9);
}
