// "aggregation" as a pure unit: toward the centroid of those heard, stop close to it or when blocked.
#include <gtest/gtest.h>

#include "robot_agent/controllers/aggregation.hpp"
#include "tests/robot_agent/behaviour_test_util.hpp"

namespace swarm::agent {
namespace {

using namespace testing_util;

TEST(Aggregation, TowardTheCentroidOfThoseHeard) {
  AggregationController controller(default_aggregation_params(), context_for("fb0"));
  const Pose2 me{0, 0, kPi / 4};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, 1, 0, me), packet_from(2, 1, 2, me)};
  const FootBotActions actions = controller.step(readings);
  const AggregationStatus& status = controller.status();
  EXPECT_EQ(status.heard, 2);
  EXPECT_NEAR(status.centroid.x(), 1.0, 1e-12);
  EXPECT_NEAR(status.centroid.y(), 1.0, 1e-12);
  EXPECT_NEAR(status.wanted.x(), 0.5, 1e-12);  // gain 0.5 /s * (1, 1) m
  EXPECT_NEAR(status.wanted.y(), 0.5, 1e-12);
  // Facing it: straight on at max_speed 0.15 m/s.
  EXPECT_NEAR(status.command.velocity.speed, 0.15, 1e-12);
  EXPECT_NEAR(actions.left_wheel_speed, 0.15 / 0.032, 1e-9);
  EXPECT_NEAR(actions.right_wheel_speed, 0.15 / 0.032, 1e-9);
  EXPECT_FALSE(status.stopped);
}

TEST(Aggregation, StopsCloseToTheCentroidAndAlone) {
  AggregationController controller(default_aggregation_params(), context_for("fb0"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, 0.5, 0, me), packet_from(2, -0.4, 0.1, me)};  // centroid 0.07 m away
  FootBotActions actions = controller.step(readings);
  EXPECT_TRUE(controller.status().stopped);
  EXPECT_EQ(actions.left_wheel_speed, 0.0);
  EXPECT_EQ(actions.leds[0].g, 255);
  AggregationController alone(default_aggregation_params(), context_for("fb0"));
  actions = alone.step(at(me));
  EXPECT_EQ(actions.right_wheel_speed, 0.0);
  EXPECT_EQ(actions.leds[0].r, 255);
}

TEST(Aggregation, SlidesAlongWhatItTouchesAndStopsWhenBlocked) {
  FootBotReadings readings = at({0, 0, 0});
  readings.proximity[0] = {0.5, 0.0};  // something straight ahead, at blocked_reading
  // Wanted (1, 1): the +x part is removed entirely, the +y part stays.
  Eigen::Vector2d free = slide_along_obstacles({1, 1}, readings, 0.5);
  EXPECT_NEAR(free.x(), 0.0, 1e-12);
  EXPECT_NEAR(free.y(), 1.0, 1e-12);
  // At half the blocking reading, half of it.
  readings.proximity[0] = {0.25, 0.0};
  free = slide_along_obstacles({1, 1}, readings, 0.5);
  EXPECT_NEAR(free.x(), 0.5, 1e-12);
  // Moving away from it: untouched.
  free = slide_along_obstacles({-1, 0}, readings, 0.5);
  EXPECT_NEAR(free.x(), -1.0, 1e-12);

  // Head-on into the cluster: nothing is left of the wanted velocity, so it stops.
  AggregationController controller(default_aggregation_params(), context_for("fb0"));
  const Pose2 me{0, 0, 0};
  readings = at(me);
  readings.proximity[0] = {0.9, 0.0};
  readings.rab = {packet_from(1, 2, 0, me)};
  controller.step(readings);
  EXPECT_TRUE(controller.status().stopped);
}

}  // namespace
}  // namespace swarm::agent
