// The pieces the behaviour controllers share, as pure units: the motion layout of the range-and-bearing payload,
// the step clock, the neighbour table, the proximity repulsion and the steering.
#include <gtest/gtest.h>

#include <cmath>

#include "robot_agent/controllers/neighbours.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"
#include "robot_agent/controllers/steering.hpp"

namespace swarm::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;

RabReading packet_from(int index, double x, double y, const Pose2& pose, std::optional<rab::MotionState> motion = {}) {
  RabReading packet;
  packet.range = std::hypot(x - pose.x, y - pose.y);
  packet.horizontal_bearing = std::atan2(y - pose.y, x - pose.x) - pose.yaw;
  packet.data = rab::encode(rab::kFootBot, index);
  if (motion) rab::encode_motion(packet.data, *motion);
  return packet;
}

TEST(MotionLayout, RoundTrip) {
  RabPayload payload = rab::encode(rab::kFootBot, 7);
  rab::encode_motion(payload, {1.0, 0.1234, -0.05, 5});
  EXPECT_EQ(payload[0], 'S');
  EXPECT_EQ(payload[2], 7);
  EXPECT_EQ(payload[9], 0x80 | 5);
  // 0.1234 m/s = 123 mm/s = 0x007B, little-endian.
  EXPECT_EQ(payload[5], 0x7B);
  EXPECT_EQ(payload[6], 0x00);
  const auto motion = rab::decode_motion(payload);
  ASSERT_TRUE(motion.has_value());
  EXPECT_NEAR(motion->heading, 1.0, kPi / 32768);
  EXPECT_NEAR(motion->vx, 0.123, 1e-12);
  EXPECT_NEAR(motion->vy, -0.05, 1e-12);
  EXPECT_EQ(motion->count, 5);
  // Headings wrap into [-pi, pi); counts clamp to 0..127.
  rab::encode_motion(payload, {3 * kPi / 2, 0, 0, 1000});
  EXPECT_NEAR(rab::decode_motion(payload)->heading, -kPi / 2, kPi / 32768);
  EXPECT_EQ(rab::decode_motion(payload)->count, 127);
  rab::encode_motion(payload, {kPi, 0, 0, -3});
  EXPECT_NEAR(std::abs(rab::decode_motion(payload)->heading), kPi, kPi / 32768);
  EXPECT_EQ(rab::decode_motion(payload)->count, 0);
}

TEST(MotionLayout, ChainPayloadsAreNotMotion) {
  // The line formation's chain layout keeps byte 9 at 0: the two layouts never read as each other.
  RabPayload payload = rab::encode(rab::kFootBot, 3);
  rab::encode_chain(payload, {2, 4, -30.0, 30.0});
  EXPECT_EQ(payload[9], 0);
  EXPECT_FALSE(rab::decode_motion(payload).has_value());
  EXPECT_FALSE(rab::decode_motion(RabPayload{}).has_value());
}

TEST(StepClock, TickPeriodUntilTimeAdvancesAndStaleAfterAGap) {
  StepClock clock(0.1);
  auto step = clock.advance(5.0);
  EXPECT_DOUBLE_EQ(step.dt, 0.1);
  EXPECT_DOUBLE_EQ(step.now, 0.0);
  step = clock.advance(5.2);
  EXPECT_NEAR(step.dt, 0.2, 1e-12);
  EXPECT_NEAR(step.now, 0.2, 1e-12);
  step = clock.advance(5.2);  // time did not advance: one tick period
  EXPECT_DOUBLE_EQ(step.dt, 0.1);
  EXPECT_FALSE(step.stale);
  step = clock.advance(7.0);  // 18 tick periods later
  EXPECT_TRUE(step.stale);
  EXPECT_DOUBLE_EQ(step.dt, 0.1);
}

TEST(NeighbourTable, PositionsDuplicatesAndOwnIndex) {
  NeighbourTable table({0, 0, true}, 1);
  StepClock clock(0.1);
  const Pose2 me{1, 1, kPi / 2};
  std::vector<RabReading> packets{packet_from(2, 3, 1, me), packet_from(2, 2, 1, me), packet_from(1, 0, 0, me),
                                  packet_from(4, 1, 0, me)};
  RabReading eye_bot = packet_from(5, 1, 2, me);
  eye_bot.data = rab::encode(rab::kEyeBot, 5);
  packets.push_back(eye_bot);
  RabReading untagged = packet_from(6, 1, 2, me);
  untagged.data = RabPayload{};
  packets.push_back(untagged);
  const auto& known = table.update(packets, me, clock.advance(0));
  ASSERT_EQ(known.size(), 2u);  // fb2 (the nearer packet) and fb4; not itself, the eye-bot or the untagged one
  EXPECT_EQ(known[0].index, 2);
  EXPECT_NEAR(known[0].distance, 1.0, 1e-12);
  EXPECT_NEAR(known[0].position.x(), 2.0, 1e-12);
  EXPECT_NEAR(known[0].position.y(), 1.0, 1e-12);
  EXPECT_NEAR(known[0].direction, 0.0, 1e-12);
  EXPECT_TRUE(known[0].fresh);
  EXPECT_EQ(known[1].index, 4);
  EXPECT_NEAR(known[1].direction, -kPi / 2, 1e-12);
}

TEST(NeighbourTable, RateFilterAndMemory) {
  NeighbourTable table({0.25, 0, true}, 0);
  StepClock clock(0.1);
  const Pose2 me{0, 0, 0};
  table.update({packet_from(1, 1.0, 0, me, rab::MotionState{0, 0.5, 0, 0})}, me, clock.advance(0.0));
  auto known = table.update({packet_from(1, 1.1, 0, me, rab::MotionState{0, 0.5, 0, 0})}, me, clock.advance(0.1));
  ASSERT_EQ(known.size(), 1u);
  EXPECT_NEAR(known[0].rate, 1.0, 1e-9);  // (1.1 - 1.0) / 0.1, unfiltered
  // Lost for two ticks: remembered, moved on with the velocity it told, no relative speed.
  table.update({}, me, clock.advance(0.2));
  known = table.update({}, me, clock.advance(0.3));
  ASSERT_EQ(known.size(), 1u);
  EXPECT_FALSE(known[0].fresh);
  EXPECT_NEAR(known[0].position.x(), 1.1 + 0.2 * 0.5, 1e-9);
  EXPECT_NEAR(known[0].distance, 1.2, 1e-9);
  EXPECT_EQ(known[0].rate, 0.0);
  // Past the timeout: forgotten.
  known = table.update({}, me, clock.advance(0.4));
  EXPECT_TRUE(known.empty());
}

TEST(NeighbourTable, LowPassedRate) {
  NeighbourTable table({0, 0.1, true}, 0);  // time constant 0.1 s = one tick: smoothing 1/2
  StepClock clock(0.1);
  const Pose2 me{0, 0, 0};
  table.update({packet_from(1, 1.0, 0, me)}, me, clock.advance(0.0));
  table.update({packet_from(1, 1.1, 0, me)}, me, clock.advance(0.1));                      // first rate: raw, 1.0
  const auto& known = table.update({packet_from(1, 1.1, 0, me)}, me, clock.advance(0.2));  // raw 0
  EXPECT_NEAR(known[0].rate, 0.5, 1e-9);
}

TEST(NeighbourTable, StaleStepForgets) {
  NeighbourTable table({5, 0, true}, 0);
  StepClock clock(0.1);
  const Pose2 me{0, 0, 0};
  table.update({packet_from(1, 1.0, 0, me)}, me, clock.advance(0.0));
  EXPECT_TRUE(table.update({}, me, clock.advance(10.0)).empty());
}

TEST(ProximityRepulsion, OppositeEachReadingInTheWorldFrame) {
  FootBotReadings readings;
  readings.pose = {0, 0, kPi / 2};
  readings.proximity[0] = {0.5, 0.0};      // straight ahead = world +y
  readings.proximity[6] = {1.0, kPi / 2};  // to the left = world -x
  const Eigen::Vector2d push = proximity_repulsion(readings, 2.0);
  EXPECT_NEAR(push.x(), 2.0, 1e-12);
  EXPECT_NEAR(push.y(), -1.0, 1e-12);
  EXPECT_EQ(proximity_repulsion(readings, 0).norm(), 0.0);
}

TEST(Steering, ForwardTurnAndStop) {
  const SteeringParams params = default_steering_params();
  // Aligned: full wanted speed (capped at max_speed), no turn; eq. (13) gives v / r on both wheels.
  SteeringCommand command = steer({0.1, 0}, 0, params);
  EXPECT_NEAR(command.velocity.speed, 0.1, 1e-12);
  EXPECT_NEAR(command.velocity.yaw_rate, 0, 1e-12);
  EXPECT_NEAR(command.wheels.left, 0.1 / 0.032, 1e-9);
  EXPECT_NEAR(command.wheels.right, 0.1 / 0.032, 1e-9);
  command = steer({1.0, 0}, 0, params);
  EXPECT_NEAR(command.velocity.speed, 0.2, 1e-12);
  // 60 degrees off: half the speed, turn at turn_gain * error toward it (counter-clockwise: right wheel faster).
  command = steer({0.1 * std::cos(kPi / 3), 0.1 * std::sin(kPi / 3)}, 0, params);
  EXPECT_NEAR(command.velocity.speed, 0.05, 1e-12);
  EXPECT_NEAR(command.velocity.yaw_rate, 3.0, 1e-9);  // turn_gain 3 * pi / 3 = 3.14, clamped to max_turn_rate 3
  EXPECT_GT(command.wheels.right, command.wheels.left);
  // Behind: turn on the spot; with reverse allowed, back straight up instead.
  command = steer({-0.1, 0}, 0, params);
  EXPECT_EQ(command.velocity.speed, 0.0);
  SteeringParams reverse = params;
  reverse.allow_reverse = true;
  command = steer({-0.1, 0}, 0, reverse);
  EXPECT_NEAR(command.velocity.speed, -0.1, 1e-12);
  EXPECT_NEAR(command.velocity.yaw_rate, 0, 1e-12);
  // Vanishing velocity: stop, no turning toward it.
  command = steer({0, 0.5 * kStopSpeed}, 0, params);
  EXPECT_EQ(command.velocity.speed, 0.0);
  EXPECT_EQ(command.velocity.yaw_rate, 0.0);
  EXPECT_EQ(command.wheels.left, 0.0);
}

TEST(Steering, WheelLimitSlowsBothTogether) {
  SteeringParams params = default_steering_params();
  params.max_speed = 1.0;
  params.max_wheel_speed = 5.0;
  const SteeringCommand command = steer({1.0, 0}, 0, params);
  EXPECT_NEAR(command.wheels.left, 5.0, 1e-9);
  EXPECT_NEAR(command.velocity.speed, 5.0 * 0.032, 1e-9);
}

}  // namespace
}  // namespace swarm::agent
