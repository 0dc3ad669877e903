// "spring_damper_line" as a pure unit: hand-made readings in, actions and status checked by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "robot_agent/controllers/line_formation.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;

ControllerContext context_for(const std::string& id) {
  ControllerContext context;
  context.robot_id = id;
  context.tick_period = 0.1;
  return context;
}

// Only the thesis' links, so each test switches on the term it checks.
LineFormationParams links_only() {
  LineFormationParams params = default_line_formation_params();
  params.k_bend = 0;
  params.k_avoid = 0;
  params.k_gather = 0;
  params.rate_filter = 0;
  params.neighbour_timeout = 0;
  return params;
}

// A packet from foot-bot `index` at world position (x, y), seen by a robot at `pose`.
RabReading packet_from(int index, double x, double y, const Pose2& pose, rab::ChainView chain = {}) {
  RabReading packet;
  packet.range = std::hypot(x - pose.x, y - pose.y);
  packet.horizontal_bearing = std::atan2(y - pose.y, x - pose.x) - pose.yaw;
  packet.data = rab::encode(rab::kFootBot, index);
  rab::encode_chain(packet.data, chain);
  return packet;
}

FootBotReadings at(const Pose2& pose, double time = 0) {
  FootBotReadings readings;
  readings.pose = pose;
  readings.time = time;
  return readings;
}

TEST(RabProtocol, IndexFromTrailingDigits) {
  EXPECT_EQ(rab::robot_index("fb2"), 2);
  EXPECT_EQ(rab::robot_index("fb12"), 12);
  EXPECT_EQ(rab::robot_index("eb0"), 0);
  EXPECT_EQ(rab::robot_index("7"), 7);
  EXPECT_THROW(rab::robot_index("fb"), ParameterError);
  EXPECT_THROW(rab::robot_index(""), ParameterError);
  EXPECT_THROW(rab::robot_index("fb2a"), ParameterError);
  EXPECT_THROW(rab::robot_index("fb255"), ParameterError);   // 0xFF means "no link"
  EXPECT_THROW(rab::robot_index("fb1000"), ParameterError);
  EXPECT_EQ(rab::robot_index("fb254"), 254);
}

TEST(RabProtocol, ChainViewRoundTrip) {
  RabPayload payload = rab::encode(rab::kFootBot, 3);
  rab::encode_chain(payload, {2, -1, 0.2, -1.234});
  EXPECT_EQ(payload[0], 'S');
  EXPECT_EQ(payload[1], 0);
  EXPECT_EQ(payload[2], 3);
  EXPECT_EQ(payload[3], 2);
  EXPECT_EQ(payload[4], 0xFF);
  // 0.2 m = 200 mm = 0x00C8, little-endian.
  EXPECT_EQ(payload[5], 0xC8);
  EXPECT_EQ(payload[6], 0x00);
  const rab::ChainView chain = rab::decode_chain(payload);
  EXPECT_EQ(chain.lower, 2);
  EXPECT_EQ(chain.upper, -1);
  EXPECT_NEAR(chain.bend_x, 0.2, 1e-12);
  EXPECT_NEAR(chain.bend_y, -1.234, 1e-12);
  RabPayload other{};
  other[0] = 'X';
  EXPECT_FALSE(rab::decode(other).has_value());
}

TEST(LineFormation, RejectsAnIdWithoutIndexAndBadRange) {
  EXPECT_THROW(LineFormationController(default_line_formation_params(), context_for("footbot")), ParameterError);
  LineFormationParams params = default_line_formation_params();
  params.sensing_range = 1.0;  // not > d0
  EXPECT_THROW(LineFormationController(params, context_for("fb1")), ParameterError);
  try {
    validate(params);
    FAIL();
  } catch (const ParameterError& error) {
    EXPECT_STREQ(error.what(),
                 "controller 'spring_damper_line': sensing_range = 1 must be greater than d0 = 1");
  }
}

TEST(LineFormation, EmitsItsIdentity) {
  LineFormationController controller(links_only(), context_for("fb2"));
  const FootBotActions actions = controller.step(at({0, 0, 0}));
  EXPECT_EQ(actions.rab_data[0], 'S');
  EXPECT_EQ(actions.rab_data[1], 0);
  EXPECT_EQ(actions.rab_data[2], 2);
  EXPECT_EQ(actions.rab_data[3], 0xFF);  // no links yet
  EXPECT_EQ(actions.rab_data[4], 0xFF);
  // Alone: red, and still.
  EXPECT_EQ(actions.leds[0].r, 255);
  EXPECT_EQ(actions.leds[0].g, 0);
  EXPECT_EQ(actions.left_wheel_speed, 0.0);
  EXPECT_EQ(actions.right_wheel_speed, 0.0);
}

TEST(LineFormation, LinksToTheNearestIndicesHeard) {
  LineFormationController controller(links_only(), context_for("fb2"));
  const Pose2 pose{0, 0, 0.4};
  FootBotReadings readings = at(pose);
  readings.rab = {packet_from(0, 1, 0, pose), packet_from(1, 0, 1.2, pose), packet_from(3, -1, 0, pose),
                  packet_from(5, 0, -1, pose)};
  controller.step(readings);
  EXPECT_EQ(controller.status().lower, 1);
  EXPECT_EQ(controller.status().upper, 3);
  EXPECT_NEAR(controller.status().lower_distance, 1.2, kEps);
  // Without 1 and 3 (dead, say) the chain closes over them.
  readings.rab = {packet_from(0, 1, 0, pose), packet_from(5, 0, -1, pose)};
  controller.step(readings);
  EXPECT_EQ(controller.status().lower, 0);
  EXPECT_EQ(controller.status().upper, 5);
}

TEST(LineFormation, IgnoresOthersAndTheOutOfRange) {
  LineFormationController controller(links_only(), context_for("fb2"));
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose);
  RabReading eye_bot = packet_from(1, 1, 0, pose);
  eye_bot.data = rab::encode(rab::kEyeBot, 1);
  RabReading foreign = packet_from(1, 1, 0, pose);
  foreign.data[0] = 'Z';
  RabReading myself = packet_from(2, 1, 0, pose);
  readings.rab = {eye_bot, foreign, myself, packet_from(3, 3.5, 0, pose)};  // 3.5 m > sensing range 3
  controller.step(readings);
  EXPECT_EQ(controller.status().lower, -1);
  EXPECT_EQ(controller.status().upper, -1);
}

TEST(LineFormation, StretchedLinkTurnsTheRobotTowardItsNeighbour) {
  // fb0 at the origin heading +y; fb1 1.5 m away on its right (+x): eq. (14) 7 * 0.5 = 3.5 N toward +x;
  // eq. (18) F'_x = 3.5 (right), F'_y = 0; eq. (19) beta' = -14 -> -3 rad/s (clockwise), v_A = 0;
  // eq. (13) alpha_1' (right) = -3 * 0.058 / 0.032 = -5.4375, alpha_2' (left) = +5.4375: left wheel forward.
  LineFormationController controller(links_only(), context_for("fb0"));
  const Pose2 pose{0, 0, kPi / 2};
  FootBotReadings readings = at(pose);
  readings.rab = {packet_from(1, 1.5, 0, pose)};
  const FootBotActions actions = controller.step(readings);
  EXPECT_NEAR(controller.status().link_force.x(), 3.5, kEps);
  EXPECT_NEAR(controller.status().link_force.y(), 0.0, kEps);
  EXPECT_NEAR(controller.status().command.force.right, 3.5, kEps);
  EXPECT_NEAR(controller.status().command.force.forward, 0.0, kEps);
  EXPECT_NEAR(actions.left_wheel_speed, 5.4375, kEps);
  EXPECT_NEAR(actions.right_wheel_speed, -5.4375, kEps);
  // Same link straight ahead: forward force 3.5 N, v_A = 0.1 * 3.5 / 0.5 = 0.7 -> 0.3 m/s limit.
  LineFormationController ahead(links_only(), context_for("fb0"));
  readings.rab = {packet_from(1, 0, 1.5, pose)};
  ahead.step(readings);
  EXPECT_NEAR(ahead.status().command.force.forward, 3.5, kEps);
  EXPECT_NEAR(ahead.status().command.velocity.speed, 0.3, kEps);
}

TEST(LineFormation, DamperUsesTheRangeChangeSinceTheLastStep) {
  LineFormationController controller(links_only(), context_for("fb0"));
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose, 1.0);
  // First sight: no rate yet. F = 7 * 0.5 = 3.5.
  readings.rab = {packet_from(1, 1.5, 0, pose)};
  controller.step(readings);
  EXPECT_NEAR(controller.status().link_force.x(), 3.5, kEps);
  // 0.1 s later at 1.4 m: d' = -1 m/s, F = 7 * 0.4 + 1 * -1 = 1.8.
  readings.time = 1.1;
  readings.rab = {packet_from(1, 1.4, 0, pose)};
  controller.step(readings);
  EXPECT_NEAR(controller.status().link_force.x(), 1.8, kEps);
  // The time between readings counts: 0.2 s later at 1.3 m: d' = -0.5, F = 7 * 0.3 - 0.5 = 1.6.
  readings.time = 1.3;
  readings.rab = {packet_from(1, 1.3, 0, pose)};
  controller.step(readings);
  EXPECT_NEAR(controller.status().link_force.x(), 1.6, kEps);
}

TEST(LineFormation, RateFilterSmoothsTheDamper) {
  LineFormationParams params = links_only();
  params.rate_filter = 0.3;
  LineFormationController controller(params, context_for("fb0"));
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose, 0);
  readings.rab = {packet_from(1, 1.5, 0, pose)};
  controller.step(readings);
  readings.time = 0.1;
  readings.rab = {packet_from(1, 1.4, 0, pose)};
  controller.step(readings);  // the first rate is taken as measured: -1
  EXPECT_NEAR(controller.status().link_force.x(), 7 * 0.4 - 1.0, kEps);
  readings.time = 0.2;
  readings.rab = {packet_from(1, 1.4, 0, pose)};
  controller.step(readings);  // raw 0; filtered -1 + 0.1 / (0.3 + 0.1) * (0 - -1) = -0.75
  EXPECT_NEAR(controller.status().link_force.x(), 7 * 0.4 - 0.75, kEps);
}

TEST(LineFormation, RemembersANeighbourForTheTimeout) {
  LineFormationParams params = links_only();
  params.neighbour_timeout = 0.5;
  LineFormationController controller(params, context_for("fb1"));
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose, 0);
  readings.rab = {packet_from(0, -1.2, 0, pose), packet_from(2, 1, 0, pose)};
  controller.step(readings);
  EXPECT_EQ(controller.status().lower, 0);
  // fb0's packets stop; 0.1 .. 0.5 s later it is still linked, at its last position.
  for (int k = 1; k <= 5; ++k) {
    readings.time = 0.1 * k;
    readings.rab = {packet_from(2, 1, 0, pose)};
    controller.step(readings);
    EXPECT_EQ(controller.status().lower, 0) << k;
    EXPECT_NEAR(controller.status().lower_distance, 1.2, kEps);
  }
  readings.time = 0.6;
  controller.step(readings);
  EXPECT_EQ(controller.status().lower, -1);
  EXPECT_EQ(controller.status().upper, 2);
}

TEST(LineFormation, WithoutTimeoutOnlyThisStepsPacketsCount) {
  LineFormationController controller(links_only(), context_for("fb1"));
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose, 0);
  readings.rab = {packet_from(0, -1.2, 0, pose)};
  controller.step(readings);
  EXPECT_EQ(controller.status().lower, 0);
  readings.time = 0.1;
  readings.rab.clear();
  controller.step(readings);
  EXPECT_EQ(controller.status().lower, -1);
}

TEST(LineFormation, BendingPullsTheMiddleTowardTheMidpoint) {
  LineFormationParams params = links_only();
  params.drive.k = 0;  // springs off: only bending
  params.drive.c = 0;
  params.k_bend = 10;
  LineFormationController controller(params, context_for("fb1"));
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose);
  readings.rab = {packet_from(0, -1, 0, pose), packet_from(2, 1, 0.4, pose)};
  const FootBotActions actions = controller.step(readings);
  // midpoint (0, 0.2) - own (0, 0), times 10: (0, 2).
  EXPECT_NEAR(controller.status().total_force.x(), 0.0, kEps);
  EXPECT_NEAR(controller.status().total_force.y(), 2.0, kEps);
  // It tells its neighbours its links and the bending vector (0, 0.2) m.
  const rab::ChainView chain = rab::decode_chain(actions.rab_data);
  EXPECT_EQ(chain.lower, 0);
  EXPECT_EQ(chain.upper, 2);
  EXPECT_NEAR(chain.bend_x, 0.0, 1e-3);
  EXPECT_NEAR(chain.bend_y, 0.2, 1e-3);
}

TEST(LineFormation, BendingReactionOnlyWhenTheMiddleAgrees) {
  LineFormationParams params = links_only();
  params.drive.k = 0;
  params.drive.c = 0;
  params.k_bend = 10;
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose);
  // fb1 says: my links are 0 (you) and 2, my bending vector is (0, 0.2): fb0 gets -10 / 2 * (0, 0.2).
  LineFormationController end(params, context_for("fb0"));
  readings.rab = {packet_from(1, 1, 0, pose, {0, 2, 0.0, 0.2})};
  end.step(readings);
  EXPECT_NEAR(end.status().total_force.x(), 0.0, kEps);
  EXPECT_NEAR(end.status().total_force.y(), -1.0, kEps);
  // fb1 links to someone else below (or has no second link): no reaction.
  LineFormationController other(params, context_for("fb0"));
  readings.rab = {packet_from(1, 1, 0, pose, {5, 2, 0.0, 0.2})};
  other.step(readings);
  EXPECT_NEAR(other.status().total_force.norm(), 0.0, kEps);
  LineFormationController single(params, context_for("fb0"));
  readings.rab = {packet_from(1, 1, 0, pose, {0, -1, 0.0, 0.2})};
  single.step(readings);
  EXPECT_NEAR(single.status().total_force.norm(), 0.0, kEps);
}

TEST(LineFormation, ProximityPushesAway) {
  LineFormationParams params = links_only();
  params.k_avoid = 5;
  LineFormationController controller(params, context_for("fb0"));
  // Heading +y; an obstacle straight ahead reads 0.5: force 5 * 0.5 = 2.5 N toward -y, i.e. backwards.
  FootBotReadings readings = at({0, 0, kPi / 2});
  readings.proximity[0] = {0.5, 0.0};
  readings.proximity[6] = {0.0, kPi / 2};
  controller.step(readings);
  EXPECT_NEAR(controller.status().total_force.x(), 0.0, kEps);
  EXPECT_NEAR(controller.status().total_force.y(), -2.5, kEps);
  EXPECT_NEAR(controller.status().command.force.forward, -2.5, kEps);
  EXPECT_LT(controller.status().command.velocity.speed, 0.0);
}

TEST(LineFormation, GatherPullsAChainEndTowardTheRendezvous) {
  LineFormationParams params = links_only();
  params.k_gather = 0.1;
  params.rendezvous_x = 0;
  params.rendezvous_y = 0;
  // Alone at (3, 4), 5 m out: 0.1 N along (-3, -4) / 5.
  LineFormationController far(params, context_for("fb0"));
  far.step(at({3, 4, 0}));
  EXPECT_NEAR(far.status().total_force.x(), -0.06, kEps);
  EXPECT_NEAR(far.status().total_force.y(), -0.08, kEps);
  // Within 1 m it fades linearly: (0.3, 0.4) -> 0.1 * (-0.3, -0.4).
  LineFormationController near(params, context_for("fb0"));
  near.step(at({0.3, 0.4, 0}));
  EXPECT_NEAR(near.status().total_force.x(), -0.03, kEps);
  EXPECT_NEAR(near.status().total_force.y(), -0.04, kEps);
  // With both links there is no pull.
  LineFormationController middle(params, context_for("fb1"));
  const Pose2 pose{3, 4, 0};
  FootBotReadings readings = at(pose);
  readings.rab = {packet_from(0, 2, 4, pose), packet_from(2, 4, 4, pose)};
  middle.step(readings);
  EXPECT_NEAR(middle.status().total_force.norm(), 0.0, kEps);
}

TEST(LineFormation, LedsShowWhetherTheLinksAreInPlace) {
  LineFormationController controller(links_only(), context_for("fb1"));
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose);
  readings.rab = {packet_from(0, -1.05, 0, pose), packet_from(2, 0.95, 0, pose)};
  FootBotActions actions = controller.step(readings);
  EXPECT_EQ(actions.leds[0].g, 255);  // green: both within 10% of d0
  EXPECT_EQ(actions.leds[0].r, 0);
  EXPECT_EQ(actions.leds[11].g, 255);
  readings.rab = {packet_from(0, -1.2, 0, pose), packet_from(2, 0.95, 0, pose)};
  actions = controller.step(readings);
  EXPECT_EQ(actions.leds[0].r, 255);  // yellow: one is 20% off
  EXPECT_EQ(actions.leds[0].g, 255);
}

TEST(LineFormation, ThreeDimensionalRangeUsesTheHorizontalDistance) {
  LineFormationController controller(links_only(), context_for("fb0"));
  const Pose2 pose{0, 0, 0};
  FootBotReadings readings = at(pose);
  RabReading packet = packet_from(1, 1.5, 0, pose);
  packet.range = 1.5 / std::cos(0.3);
  packet.vertical_bearing = 0.3;
  readings.rab = {packet};
  controller.step(readings);
  EXPECT_NEAR(controller.status().lower_distance + controller.status().upper_distance, 1.5, kEps);
}

TEST(LineFormation, SameReadingsSameActions) {
  LineFormationController a(default_line_formation_params(), context_for("fb1"));
  LineFormationController b(default_line_formation_params(), context_for("fb1"));
  for (int k = 0; k < 30; ++k) {
    const Pose2 pose{0.01 * k, -0.02 * k, 0.1 * k};
    FootBotReadings readings = at(pose, 0.1 * k);
    readings.rab = {packet_from(0, -1 + 0.01 * k, 0.3, pose), packet_from(2, 1.4, -0.2 * k, pose)};
    readings.proximity[3].value = 0.01 * k;
    const FootBotActions fa = a.step(readings);
    const FootBotActions fb = b.step(readings);
    EXPECT_EQ(fa.left_wheel_speed, fb.left_wheel_speed);
    EXPECT_EQ(fa.right_wheel_speed, fb.right_wheel_speed);
    EXPECT_EQ(fa.rab_data, fb.rab_data);
  }
}

}  // namespace
}  // namespace swarm::agent
