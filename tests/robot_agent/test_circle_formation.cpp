// "spring_damper_circle" as a pure unit: angular neighbours, the chord rest length and the radial spring.
#include <gtest/gtest.h>

#include "robot_agent/controllers/circle_formation.hpp"
#include "tests/robot_agent/behaviour_test_util.hpp"

namespace swarm::agent {
namespace {

using namespace testing_util;

CircleFormationParams springs_only() {
  CircleFormationParams params = default_circle_formation_params();
  params.k_avoid = 0;
  params.neighbour_timeout = 0;
  params.rate_filter = 0;
  return params;
}

Eigen::Vector2d on_circle(double radius, double degrees) {
  return radius * Eigen::Vector2d(std::cos(degrees * kPi / 180), std::sin(degrees * kPi / 180));
}

TEST(CircleFormation, EquallySpacedOnTheCircleIsAtRest) {
  CircleFormationParams params = springs_only();
  params.count = 12;
  CircleFormationController controller(params, context_for("fb0"));
  const Pose2 me{2, 0, kPi / 2};
  FootBotReadings readings = at(me);
  for (int i = 1; i < 12; ++i) {
    const Eigen::Vector2d p = on_circle(2, 30.0 * i);
    if ((p - Eigen::Vector2d(2, 0)).norm() <= 3) readings.rab.push_back(packet_from(i, p.x(), p.y(), me));
  }
  const FootBotActions actions = controller.step(readings);
  const CircleFormationStatus& status = controller.status();
  EXPECT_EQ(status.ahead, 1);                                          // at 30 degrees
  EXPECT_EQ(status.behind, 11);                                        // at 330 degrees
  EXPECT_NEAR(status.rest_length, 2 * 2 * std::sin(kPi / 12), 1e-12);  // the chord, 1.035 m
  EXPECT_NEAR(status.total_force.norm(), 0.0, 1e-9);
  EXPECT_NEAR(actions.left_wheel_speed, 0.0, 1e-9);
  EXPECT_EQ(actions.leds[0].g, 255);
}

TEST(CircleFormation, EstimatedCountFromTheTwoGaps) {
  CircleFormationController controller(springs_only(), context_for("fb0"));  // count 0: estimated
  const Pose2 me{2, 0, kPi / 2};
  FootBotReadings readings = at(me);
  const Eigen::Vector2d ahead = on_circle(2, 30), behind = on_circle(2, -60);
  readings.rab = {packet_from(3, ahead.x(), ahead.y(), me), packet_from(4, behind.x(), behind.y(), me)};
  controller.step(readings);
  const CircleFormationStatus& status = controller.status();
  // Gaps 30 and 60 degrees: N = 2 pi / 45 degrees = 8, rest length 2 R sin(pi / 8).
  EXPECT_NEAR(status.count, 8.0, 1e-9);
  const double rest = 4 * std::sin(kPi / 8);
  EXPECT_NEAR(status.rest_length, rest, 1e-9);
  EXPECT_NEAR(status.gap_ahead, kPi / 6, 1e-9);
  EXPECT_NEAR(status.gap_behind, kPi / 3, 1e-9);
  // eq. (14) on each link (no rate yet), along the direction to each neighbour; on the circle, no radial force.
  const Eigen::Vector2d me_p(2, 0);
  const double d_ahead = (ahead - me_p).norm(), d_behind = (behind - me_p).norm();
  const Eigen::Vector2d expected =
      7 * (d_ahead - rest) * (ahead - me_p) / d_ahead + 7 * (d_behind - rest) * (behind - me_p) / d_behind;
  EXPECT_NEAR(status.total_force.x(), expected.x(), 1e-9);
  EXPECT_NEAR(status.total_force.y(), expected.y(), 1e-9);
  // The wider gap behind pulls the robot back (clockwise: -y here), the narrow one ahead pushes it back too.
  EXPECT_LT(status.total_force.y(), 0);
}

TEST(CircleFormation, RadialSpringTowardTheCircle) {
  CircleFormationController controller(springs_only(), context_for("fb0"));
  FootBotReadings readings = at({1, 0, 0});
  controller.step(readings);
  EXPECT_NEAR(controller.status().rho, 1.0, 1e-12);
  EXPECT_NEAR(controller.status().total_force.x(), 7.0, 1e-12);  // k_radial (R - rho) = 7 (2 - 1)
  EXPECT_NEAR(controller.status().total_force.y(), 0.0, 1e-12);
  EXPECT_EQ(controller.status().ahead, -1);
}

TEST(CircleFormation, SingleNeighbourIsLinkedOnce) {
  CircleFormationController controller(springs_only(), context_for("fb0"));
  const Pose2 me{2, 0, 0};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, -1, 0, me)};  // 3 m away, opposite-ish: rest length 2 R = 4
  controller.step(readings);
  EXPECT_EQ(controller.status().ahead, 1);
  EXPECT_EQ(controller.status().behind, 1);
  EXPECT_NEAR(controller.status().rest_length, 4.0, 1e-9);
  EXPECT_NEAR(controller.status().total_force.x(), 7 * (3.0 - 4.0) * -1, 1e-9);
}

}  // namespace
}  // namespace swarm::agent
