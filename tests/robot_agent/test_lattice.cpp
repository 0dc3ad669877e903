// "spring_damper_lattice" as a pure unit: hand-made readings in, links, forces and wheel speeds checked by hand.
#include <gtest/gtest.h>

#include "robot_agent/controllers/lattice.hpp"
#include "tests/robot_agent/behaviour_test_util.hpp"

namespace swarm::agent {
namespace {

using namespace testing_util;

// Only the thesis' law: no aggregation, avoidance, memory or filter.
LatticeParams pure_law() {
  LatticeParams params = default_lattice_params();
  params.k_aggregate = 0;
  params.k_avoid = 0;
  params.neighbour_timeout = 0;
  params.rate_filter = 0;
  return params;
}

TEST(Lattice, DefaultsAreTheThesis) {
  const LatticeParams params = default_lattice_params();
  EXPECT_EQ(params.drive.k, 7.0);
  EXPECT_EQ(params.drive.c, 1.0);
  EXPECT_EQ(params.drive.lambda, 4.0);
  EXPECT_EQ(params.drive.d0, 1.0);
  EXPECT_EQ(params.sensing_range, 1.2);  // 1.2 d0 (sect. 3.8)
}

TEST(Lattice, LinksEveryNeighbourWithinSensingRange) {
  LatticeController controller(pure_law(), context_for("fb0"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, 1.1, 0, me), packet_from(2, 0, 1.3, me), packet_from(3, -0.9, 0, me)};
  const FootBotActions actions = controller.step(readings);
  const LatticeStatus& status = controller.status();
  ASSERT_EQ(status.links.size(), 2u);  // fb2 at 1.3 m is beyond SR = 1.2
  EXPECT_EQ(status.links[0], 1);
  EXPECT_EQ(status.links[1], 3);
  EXPECT_EQ(status.heard, 3);
  // eq. (14): fb1 stretched by 0.1 pulls +x with 0.7 N, fb3 compressed by 0.1 pushes +x with 0.7 N.
  EXPECT_NEAR(status.link_force.x(), 1.4, 1e-12);
  EXPECT_NEAR(status.link_force.y(), 0.0, 1e-12);
  // eq. (18): heading +x, all of it forward; eq. (19): v_A = 0.1 s * 1.4 N / 0.5 kg = 0.28 m/s; eq. (13).
  EXPECT_NEAR(status.command.force.forward, 1.4, 1e-12);
  EXPECT_NEAR(status.command.force.right, 0.0, 1e-12);
  EXPECT_NEAR(status.command.velocity.speed, 0.28, 1e-12);
  EXPECT_NEAR(actions.left_wheel_speed, 0.28 / 0.032, 1e-9);
  EXPECT_NEAR(actions.right_wheel_speed, 0.28 / 0.032, 1e-9);
  // The motion layout with count = links.
  const auto motion = rab::decode_motion(actions.rab_data);
  ASSERT_TRUE(motion.has_value());
  EXPECT_EQ(motion->count, 2);
  EXPECT_EQ(rab::decode(actions.rab_data)->index, 0);
}

TEST(Lattice, DamperUsesTheMeasuredRate) {
  LatticeController controller(pure_law(), context_for("fb0"));
  const Pose2 me{0, 0, kPi / 2};
  FootBotReadings readings = at(me, 0.0);
  readings.rab = {packet_from(1, 1.1, 0, me)};
  controller.step(readings);
  readings = at(me, 0.1);
  readings.rab = {packet_from(1, 1.2, 0, me)};
  controller.step(readings);
  // k (1.2 - 1) + c (1.2 - 1.1) / 0.1 = 1.4 + 1.0 N toward +x, which is to the robot's right (heading +y).
  EXPECT_NEAR(controller.status().link_force.x(), 2.4, 1e-9);
  EXPECT_NEAR(controller.status().command.force.right, 2.4, 1e-9);
  EXPECT_NEAR(controller.status().command.velocity.yaw_rate, -3.0, 1e-9);  // -lambda F'_x = -9.6, clamped
}

TEST(Lattice, AggregationPullsRobotsWithFewLinks) {
  LatticeParams params = pure_law();
  params.k_aggregate = 0.2;
  params.aggregate_below = 2;
  LatticeController controller(params, context_for("fb0"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(1, 2, 0, me), packet_from(2, 2, 2, me)};  // none within SR: centroid (2, 1)
  controller.step(readings);
  const double norm = std::hypot(2, 1);
  EXPECT_NEAR(controller.status().total_force.x(), 0.2 * 2 / norm, 1e-12);
  EXPECT_NEAR(controller.status().total_force.y(), 0.2 * 1 / norm, 1e-12);
  // Two links reach the threshold: the pure law only.
  LatticeController linked(params, context_for("fb0"));
  readings.rab = {packet_from(1, 1, 0, me), packet_from(2, 0, 1, me), packet_from(3, 2.5, 0, me)};
  linked.step(readings);
  EXPECT_NEAR(linked.status().total_force.norm(), 0.0, 1e-12);
}

TEST(Lattice, SensingRangeMustLieBetweenD0AndD0Sqrt3) {
  LatticeParams params = default_lattice_params();
  params.sensing_range = 1.8;
  try {
    validate(params);
    FAIL() << "sensing_range 1.8 accepted";
  } catch (const ParameterError& error) {
    EXPECT_STREQ(error.what(),
                 "controller 'spring_damper_lattice': sensing_range = 1.8 must lie strictly between d0 = 1 and d0 "
                 "sqrt(3) = 1.73205 (eq. 15: links to nearest neighbours only)");
  }
  params.sensing_range = 1.0;
  EXPECT_THROW(validate(params), ParameterError);
  params.sensing_range = 1.7;
  EXPECT_NO_THROW(validate(params));
}

TEST(Lattice, LedsSayWhetherTheLinksAreInPlace) {
  LatticeController controller(pure_law(), context_for("fb0"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  EXPECT_EQ(controller.step(readings).leds[0].r, 255);  // red: no link
  readings.rab = {packet_from(1, 1.05, 0, me)};
  const FootBotActions in_place = controller.step(readings);
  EXPECT_EQ(in_place.leds[0].g, 255);
  EXPECT_EQ(in_place.leds[0].r, 0);
}

}  // namespace
}  // namespace swarm::agent
