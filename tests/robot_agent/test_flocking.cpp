// "flocking" as a pure unit: alignment with broadcast headings, cohesion, separation, goal.
#include <gtest/gtest.h>

#include "robot_agent/controllers/flocking.hpp"
#include "tests/robot_agent/behaviour_test_util.hpp"

namespace swarm::agent {
namespace {

using namespace testing_util;

rab::MotionState heading(double yaw) { return {yaw, 0, 0, 0}; }

TEST(Flocking, AlignsWithTheBroadcastHeadings) {
  FlockingController controller(default_flocking_params(), context_for("fb0"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  // Two flockmates 1 m away on either side (no cohesion, no separation), both heading +y.
  readings.rab = {packet_from(1, 0, 1, me, heading(kPi / 2)), packet_from(2, 0, -1, me, heading(kPi / 2))};
  const FootBotActions actions = controller.step(readings);
  const FlockingStatus& status = controller.status();
  EXPECT_EQ(status.flockmates, 2);
  EXPECT_NEAR(status.alignment.x(), 0.0, 1e-4);
  EXPECT_NEAR(status.alignment.y(), 1.0, 1e-4);
  EXPECT_NEAR(status.cohesion.norm(), 0.0, 1e-12);
  EXPECT_NEAR(status.separation.norm(), 0.0, 1e-12);
  // 90 degrees off: turn on the spot, counter-clockwise, at turn_gain 2 * pi / 2 clamped to 3 rad/s.
  EXPECT_NEAR(status.command.velocity.speed, 0.0, 1e-6);
  EXPECT_NEAR(status.command.velocity.yaw_rate, 3.0, 1e-9);
  EXPECT_GT(actions.right_wheel_speed, actions.left_wheel_speed);
  EXPECT_NEAR(rab::decode_motion(actions.rab_data)->heading, 0.0, 1e-12);
}

TEST(Flocking, CohesionAndSeparation) {
  FlockingController controller(default_flocking_params(), context_for("fb0"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, 0.3, 0, me, heading(0)), packet_from(2, 1.5, 0, me, heading(0))};
  controller.step(readings);
  const FlockingStatus& status = controller.status();
  EXPECT_NEAR(status.cohesion.x(), 0.9 / 2.0, 1e-9);             // centroid 0.9 m ahead / flock_range 2 m
  EXPECT_NEAR(status.separation.x(), -(0.6 - 0.3) / 0.6, 1e-9);  // fb1 within 0.6 m
  // wanted = 1 * (1, 0) + 0.5 * 0.45 - 2 * 0.5 = 0.225 forward: cruise straight on.
  EXPECT_NEAR(status.wanted.x(), 0.225, 1e-4);
  EXPECT_NEAR(status.command.velocity.speed, 0.1, 1e-6);
}

TEST(Flocking, GoalAndLoneRobots) {
  FlockingParams params = default_flocking_params();
  params.goal_x = 0;
  params.goal_y = -3;  // any length: a direction
  FlockingController controller(params, context_for("fb0"));
  controller.step(at({0, 0, 0}));
  EXPECT_NEAR(controller.status().wanted.x(), 0.0, 1e-12);
  EXPECT_NEAR(controller.status().wanted.y(), -0.5, 1e-12);  // w_goal 0.5
  // Alone and without a goal: keeps its heading at cruise speed.
  FlockingController lone(default_flocking_params(), context_for("fb0"));
  const FootBotActions actions = lone.step(at({0, 0, 1.0}));
  EXPECT_NEAR(lone.status().command.velocity.speed, 0.1, 1e-12);
  EXPECT_NEAR(lone.status().command.velocity.yaw_rate, 0.0, 1e-12);
  EXPECT_EQ(actions.leds[0].r, 255);
}

}  // namespace
}  // namespace swarm::agent
