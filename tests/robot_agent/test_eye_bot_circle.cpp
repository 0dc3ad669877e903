// "eye_bot_circle" as a pure unit: hand-made readings in, flight commands checked by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "robot_agent/controllers/eye_bot_circle.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;

ControllerContext context_for(const std::string& id) {
  ControllerContext context;
  context.robot_id = id;
  return context;
}

EyeBotReadings flying_at(double x, double y, double yaw = 0) {
  EyeBotReadings readings;
  readings.x = x;
  readings.y = y;
  readings.z = 3.0;
  readings.altitude = 3.0;
  readings.yaw = yaw;
  readings.flight_state = FlightState::Flying;
  return readings;
}

// A packet from eye-bot `index` at world (x, y, z), as the eye-bot of `readings` receives it.
RabReading packet_from(int index, double x, double y, double z, const EyeBotReadings& readings) {
  const double dx = x - readings.x, dy = y - readings.y, dz = z - readings.z;
  RabReading packet;
  packet.range = std::sqrt(dx * dx + dy * dy + dz * dz);
  packet.horizontal_bearing = std::atan2(dy, dx) - readings.yaw;
  packet.vertical_bearing = std::atan2(dz, std::hypot(dx, dy));
  packet.data = rab::encode(rab::kEyeBot, index);
  return packet;
}

// A circling controller: one step at altitude to leave take-off.
EyeBotCircleController circling(const std::string& id = "eb0") {
  EyeBotCircleController controller(default_eye_bot_circle_params(), context_for(id));
  controller.step(flying_at(1.5, 0));
  return controller;
}

TEST(EyeBotCircle, RejectsAnIdWithoutIndex) {
  EXPECT_THROW(EyeBotCircleController(default_eye_bot_circle_params(), context_for("eyebot")), ParameterError);
}

TEST(EyeBotCircle, TakesOffStraightUpFromWhereItStarted) {
  EyeBotCircleController controller(default_eye_bot_circle_params(), context_for("eb3"));
  EyeBotReadings readings;
  readings.x = 0.5;
  readings.y = 0;
  readings.yaw = 0.2;
  EyeBotActions actions = controller.step(readings);
  EXPECT_EQ(actions.mode, FlightMode::GoTo);
  EXPECT_EQ(actions.x, 0.5);
  EXPECT_EQ(actions.y, 0.0);
  EXPECT_EQ(actions.z, 3.0);
  EXPECT_EQ(actions.yaw, 0.2);
  EXPECT_EQ(actions.rab_data[0], 'S');
  EXPECT_EQ(actions.rab_data[1], 1);
  EXPECT_EQ(actions.rab_data[2], 3);
  // Drifting on the way up does not move the target.
  readings.x = 0.55;
  readings.altitude = readings.z = 1.0;
  readings.flight_state = FlightState::TakingOff;
  actions = controller.step(readings);
  EXPECT_EQ(actions.mode, FlightMode::GoTo);
  EXPECT_EQ(actions.x, 0.5);
  EXPECT_FALSE(controller.status().circling);
}

TEST(EyeBotCircle, CirclesOnlyWhenFlyingAtAltitude) {
  EyeBotCircleController controller(default_eye_bot_circle_params(), context_for("eb0"));
  EyeBotReadings readings = flying_at(0.5, 0);
  readings.altitude = 2.85;  // 0.15 m short
  EXPECT_EQ(controller.step(readings).mode, FlightMode::GoTo);
  readings.altitude = 3.0;
  readings.flight_state = FlightState::TakingOff;
  EXPECT_EQ(controller.step(readings).mode, FlightMode::GoTo);
  readings.altitude = 2.95;
  readings.flight_state = FlightState::Flying;
  EXPECT_EQ(controller.step(readings).mode, FlightMode::Velocity);
  // And keeps circling if the altitude sags.
  readings.altitude = 2.5;
  const EyeBotActions actions = controller.step(readings);
  EXPECT_EQ(actions.mode, FlightMode::Velocity);
  EXPECT_EQ(actions.z, 3.0);
}

TEST(EyeBotCircle, AloneOnTheCircleItOrbitsCounterClockwise) {
  EyeBotCircleController controller = circling();
  // At (1.5, 0): e_rho = (1, 0), e_theta = (0, 1); v_r = 0, v_t = 0.3.
  const EyeBotActions actions = controller.step(flying_at(1.5, 0, 0.7));
  EXPECT_EQ(actions.mode, FlightMode::Velocity);
  EXPECT_NEAR(actions.vx, 0.0, kEps);
  EXPECT_NEAR(actions.vy, 0.3, kEps);
  EXPECT_EQ(actions.z, 3.0);
  EXPECT_EQ(actions.yaw, 0.7);
  EXPECT_EQ(controller.status().neighbours, 0);
}

TEST(EyeBotCircle, RadialCorrection) {
  EyeBotCircleController controller = circling();
  // At (1, 0): v_r = 1 * (1.5 - 1) = 0.5 outward: (0.5, 0.3).
  EyeBotActions actions = controller.step(flying_at(1, 0));
  EXPECT_NEAR(actions.vx, 0.5, kEps);
  EXPECT_NEAR(actions.vy, 0.3, kEps);
  // At (0, 2): theta = pi/2, e_rho = (0, 1), e_theta = (-1, 0); v_r = -0.5: (-0.3, -0.5).
  actions = controller.step(flying_at(0, 2));
  EXPECT_NEAR(controller.status().theta, kPi / 2, kEps);
  EXPECT_NEAR(actions.vx, -0.3, kEps);
  EXPECT_NEAR(actions.vy, -0.5, kEps);
  // Far out the command is limited to 1 m/s: at (10, 0), (-8.5, 0.3) scaled to length 1.
  actions = controller.step(flying_at(10, 0));
  EXPECT_NEAR(std::hypot(actions.vx, actions.vy), 1.0, kEps);
  EXPECT_NEAR(actions.vy / actions.vx, 0.3 / -8.5, kEps);
}

TEST(EyeBotCircle, GapRuleSpeedsUpTowardTheLargerGap) {
  EyeBotCircleController controller = circling();
  // Me at angle 0, yaw 0.7 (bearings are in my frame); neighbours at 100 degrees (ahead) and -80 degrees
  // (behind). gap_ahead - gap_behind = 20 degrees = 0.349 rad:
  // v_t = 0.3 + 0.5 * 1.5 * 0.349 / 2 = 0.3 + 0.1309 = 0.4309.
  EyeBotReadings readings = flying_at(1.5, 0, 0.7);
  const double a = 100 * kPi / 180, b = -80 * kPi / 180;
  readings.rab = {packet_from(1, 1.5 * std::cos(a), 1.5 * std::sin(a), 3.0, readings),
                  packet_from(2, 1.5 * std::cos(b), 1.5 * std::sin(b), 3.0, readings)};
  const EyeBotActions actions = controller.step(readings);
  EXPECT_EQ(controller.status().neighbours, 2);
  EXPECT_NEAR(controller.status().gap_ahead, a, kEps);
  EXPECT_NEAR(controller.status().gap_behind, -b, kEps);
  const double expected = 0.3 + 0.5 * 1.5 * (20 * kPi / 180) / 2;
  EXPECT_NEAR(controller.status().tangential_speed, expected, kEps);
  EXPECT_NEAR(actions.vx, 0.0, kEps);
  EXPECT_NEAR(actions.vy, expected, kEps);
}

TEST(EyeBotCircle, NeighboursAtAnotherAltitudeUseTheHorizontalDistance) {
  EyeBotCircleController controller = circling();
  // The neighbour at 90 degrees is 1 m higher: its range is longer, its vertical bearing positive; its polar
  // angle must still be 90 degrees. One neighbour: gaps 90 and 270 degrees, v_t = 0.3 - 0.75 * pi/2 / 2 -> 0.
  EyeBotReadings readings = flying_at(1.5, 0, -1.0);
  readings.rab = {packet_from(1, 0, 1.5, 4.0, readings)};
  controller.step(readings);
  EXPECT_NEAR(controller.status().gap_ahead, kPi / 2, kEps);
  EXPECT_NEAR(controller.status().gap_behind, 3 * kPi / 2, kEps);
  EXPECT_NEAR(controller.status().tangential_speed, 0.0, kEps);  // clamped: never backwards
}

TEST(EyeBotCircle, TangentialSpeedAtMostTwiceTheOrbitSpeed) {
  EyeBotCircleController controller = circling();
  // A neighbour just behind: gap ahead 350 degrees, behind 10 degrees: clamped to 0.6 m/s.
  EyeBotReadings readings = flying_at(1.5, 0);
  const double b = -10 * kPi / 180;
  readings.rab = {packet_from(1, 1.5 * std::cos(b), 1.5 * std::sin(b), 3.0, readings)};
  controller.step(readings);
  EXPECT_NEAR(controller.status().tangential_speed, 0.6, kEps);
}

TEST(EyeBotCircle, EvenlySpacedNeighboursKeepTheOrbitSpeed) {
  EyeBotCircleController controller = circling();
  EyeBotReadings readings = flying_at(1.5, 0, 2.0);
  for (int i = 1; i < 4; ++i) {
    const double angle = i * kPi / 2;
    readings.rab.push_back(packet_from(i, 1.5 * std::cos(angle), 1.5 * std::sin(angle), 3.0, readings));
  }
  controller.step(readings);
  EXPECT_EQ(controller.status().neighbours, 3);
  EXPECT_NEAR(controller.status().tangential_speed, 0.3, kEps);
}

TEST(EyeBotCircle, IgnoresFootBotsAndForeignPackets) {
  EyeBotCircleController controller = circling();
  EyeBotReadings readings = flying_at(1.5, 0);
  RabReading foot_bot = packet_from(1, 0, 1.5, 0, readings);
  foot_bot.data = rab::encode(rab::kFootBot, 1);
  RabReading foreign = packet_from(2, 0, -1.5, 3, readings);
  foreign.data[0] = 'Q';
  RabReading myself = packet_from(0, -1.5, 0, 3, readings);
  readings.rab = {foot_bot, foreign, myself};
  controller.step(readings);
  EXPECT_EQ(controller.status().neighbours, 0);
  EXPECT_NEAR(controller.status().tangential_speed, 0.3, kEps);
}

TEST(EyeBotCircle, RemembersALostNeighbourForTheTimeoutWhileItOrbits) {
  EyeBotCircleController controller = circling();
  EyeBotReadings readings = flying_at(1.5, 0);
  readings.rab = {packet_from(1, 0, 1.5, 3.0, readings)};  // at 90 degrees
  controller.step(readings);
  EXPECT_EQ(controller.status().neighbours, 1);
  EXPECT_NEAR(controller.status().gap_ahead, kPi / 2, kEps);
  // Its packets stop. For 0.5 s (5 ticks of 0.1 s: readings.time does not advance here) it is counted where it
  // would be at the orbit rate 0.3 / 1.5 = 0.2 rad/s.
  readings.rab.clear();
  for (int k = 1; k <= 5; ++k) {
    controller.step(readings);
    EXPECT_EQ(controller.status().neighbours, 1) << k;
    EXPECT_NEAR(controller.status().gap_ahead, kPi / 2 + 0.2 * 0.1 * k, 1e-9) << k;
  }
  controller.step(readings);
  EXPECT_EQ(controller.status().neighbours, 0);
}

TEST(EyeBotCircle, OffCentreCircle) {
  EyeBotCircleParams params = default_eye_bot_circle_params();
  params.centre_x = 2;
  params.centre_y = -1;
  EyeBotCircleController controller(params, context_for("eb0"));
  // On the circle straight above the centre: (2, 0.5), theta = pi/2: v = v_t e_theta = (-0.3, 0).
  const EyeBotActions actions = controller.step(flying_at(2, 0.5));
  EXPECT_NEAR(actions.vx, -0.3, kEps);
  EXPECT_NEAR(actions.vy, 0.0, kEps);
}

TEST(EyeBotCircle, AtTheCentreItLeavesAlongX) {
  EyeBotCircleController controller = circling();
  const EyeBotActions actions = controller.step(flying_at(0, 0));
  // rho = 0: theta taken as 0, v_r = 1.5, v_t = 0.3: (1.5, 0.3) limited to 1 m/s.
  EXPECT_NEAR(std::hypot(actions.vx, actions.vy), 1.0, kEps);
  EXPECT_GT(actions.vx, 0.9);
}

}  // namespace
}  // namespace swarm::agent
