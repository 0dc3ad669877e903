// "dispersion" as a pure unit: away from those within `distance`, backwards if that needs less turning.
#include <gtest/gtest.h>

#include "robot_agent/controllers/dispersion.hpp"
#include "tests/robot_agent/behaviour_test_util.hpp"

namespace swarm::agent {
namespace {

using namespace testing_util;

TEST(Dispersion, AwayFromThoseTooClose) {
  DispersionController controller(default_dispersion_params(), context_for("fb0"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, 0.5, 0, me), packet_from(2, 0, 1.5, me)};  // fb2 is beyond 1 m
  const FootBotActions actions = controller.step(readings);
  const DispersionStatus& status = controller.status();
  EXPECT_EQ(status.too_close, 1);
  EXPECT_NEAR(status.wanted.x(), -0.25, 1e-12);  // gain 0.5 * (1 - 0.5) m, away from fb1
  EXPECT_NEAR(status.wanted.y(), 0.0, 1e-12);
  // Straight behind: it backs up at max_speed 0.15 m/s rather than turning round.
  EXPECT_NEAR(status.command.velocity.speed, -0.15, 1e-12);
  EXPECT_NEAR(actions.left_wheel_speed, -0.15 / 0.032, 1e-9);
  EXPECT_NEAR(actions.right_wheel_speed, -0.15 / 0.032, 1e-9);
  EXPECT_EQ(rab::decode_motion(actions.rab_data)->count, 1);
}

TEST(Dispersion, AtLeastMinSpeedAndStopsWhenClear) {
  DispersionController controller(default_dispersion_params(), context_for("fb0"));
  const Pose2 me{0, 0, kPi / 2};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, 0, -0.95, me)};  // 0.5 * 0.05 = 0.025 m/s, raised to min_speed 0.05
  controller.step(readings);
  EXPECT_NEAR(controller.status().wanted.y(), 0.05, 1e-12);
  EXPECT_NEAR(controller.status().command.velocity.speed, 0.05, 1e-12);
  readings.rab = {packet_from(1, 0, -1.05, me)};
  const FootBotActions actions = controller.step(readings);
  EXPECT_EQ(controller.status().too_close, 0);
  EXPECT_EQ(actions.left_wheel_speed, 0.0);
  EXPECT_EQ(actions.right_wheel_speed, 0.0);
  EXPECT_EQ(actions.leds[0].g, 255);
}

TEST(Dispersion, WallsPushWhileMoving) {
  DispersionController controller(default_dispersion_params(), context_for("fb0"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, -0.5, 0, me)};
  readings.proximity[0] = {1.0, 0.0};  // a wall ahead
  controller.step(readings);
  // 0.25 m/s away from fb1 (+x), 0.2 m/s back from the wall (-x).
  EXPECT_NEAR(controller.status().wanted.x(), 0.05, 1e-12);
}

}  // namespace
}  // namespace swarm::agent
