// footbot_diffusion against hand-computed cases: nothing seen, an obstacle dead ahead but faint, one to the
// left, one to the right, one behind; the message layout; the registry's parameter checks.
#include "robot_agent/controllers/footbot_diffusion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "robot_agent/control_interface/controller.hpp"

namespace swarm::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The foot-bot ring: sensor i at angle (i + 0.5) * 15 degrees, wrapped to (-pi, pi], as the world reports it.
FootBotReadings ring(double seen_value, int seen_sensor) {
  FootBotReadings r;
  for (std::size_t i = 0; i < kProximitySensors; ++i) {
    double a = (static_cast<double>(i) + 0.5) * 2.0 * kPi / kProximitySensors;
    if (a > kPi) a -= 2.0 * kPi;
    r.proximity[i].angle = a;
    r.proximity[i].value = static_cast<int>(i) == seen_sensor ? seen_value : 0.0;
  }
  r.tick = 258;
  return r;
}

DiffusionController make(const std::string& id = "fb7") {
  ControllerContext context;
  context.robot_id = id;
  return DiffusionController(default_diffusion_params(), context);
}

// 5 cm/s at the rim of a 0.032 m wheel: 1.5625 rad/s.
constexpr double kWheel = 0.05 / 0.032;

TEST(FootBotDiffusion, NothingSeenDrivesStraight) {
  DiffusionController c = make();
  const FootBotActions a = c.step(ring(0.0, -1));
  EXPECT_DOUBLE_EQ(a.left_wheel_speed, kWheel);
  EXPECT_DOUBLE_EQ(a.right_wheel_speed, kWheel);
}

// Sensor 0 sits at +7.5 degrees, on the cone's edge (alpha = 7.5 is inclusive); reading 0.5 gives a mean vector
// of length 0.5 / 24 = 0.0208 < delta 0.1: still straight.
TEST(FootBotDiffusion, FaintObstacleInsideTheConeStillGoesStraight) {
  DiffusionController c = make();
  const FootBotActions a = c.step(ring(0.5, 0));
  EXPECT_DOUBLE_EQ(a.left_wheel_speed, kWheel);
  EXPECT_DOUBLE_EQ(a.right_wheel_speed, kWheel);
}

// Sensor 0 (+7.5 degrees) at 1.0 and sensor 23 (-7.5 degrees) at 0.9: the mean vector is
// (1.9 cos 7.5deg / 24, 0.1 sin 7.5deg / 24) = (0.0785, 0.00054), angle +0.4 degrees (inside the cone) but length
// 0.0785 > delta 0.05: too close to go on; it leans left, so the right wheel stops.
TEST(FootBotDiffusion, CloseObstacleAheadTurnsAway) {
  ControllerContext context;
  context.robot_id = "fb1";
  DiffusionParams params = default_diffusion_params();
  params.delta = 0.05;
  DiffusionController c(params, context);
  FootBotReadings r = ring(1.0, 0);
  r.proximity[23].value = 0.9;  // slightly less on the right: the mean leans left (angle > 0)
  const FootBotActions a = c.step(r);
  EXPECT_DOUBLE_EQ(a.left_wheel_speed, kWheel);  // obstacle left of centre: right wheel stops, turn clockwise
  EXPECT_DOUBLE_EQ(a.right_wheel_speed, 0.0);
}

TEST(FootBotDiffusion, ObstacleOnTheLeftStopsTheRightWheel) {
  DiffusionController c = make();
  const FootBotActions a = c.step(ring(0.8, 5));  // sensor 5: 82.5 degrees
  EXPECT_DOUBLE_EQ(a.left_wheel_speed, kWheel);
  EXPECT_DOUBLE_EQ(a.right_wheel_speed, 0.0);
}

TEST(FootBotDiffusion, ObstacleOnTheRightStopsTheLeftWheel) {
  DiffusionController c = make();
  const FootBotActions a = c.step(ring(0.8, 18));  // sensor 18: 277.5 degrees = -82.5
  EXPECT_DOUBLE_EQ(a.left_wheel_speed, 0.0);
  EXPECT_DOUBLE_EQ(a.right_wheel_speed, kWheel);
}

// As in ARGoS: outside the cone means turn, even for an obstacle behind (sensor 12: 187.5 degrees = -172.5).
TEST(FootBotDiffusion, ObstacleBehindAlsoTurns) {
  DiffusionController c = make();
  const FootBotActions a = c.step(ring(0.3, 12));
  EXPECT_DOUBLE_EQ(a.left_wheel_speed, 0.0);
  EXPECT_DOUBLE_EQ(a.right_wheel_speed, kWheel);
}

TEST(FootBotDiffusion, SendsItsIndexAndTheTickEveryTick) {
  DiffusionController c = make("fb9999");
  const FootBotActions a = c.step(ring(0.0, -1));
  // 9999 = 0x0000270f, tick 258 = 0x00000102, little-endian, then 0xd1 0xff.
  const RabPayload expected = {0x0f, 0x27, 0x00, 0x00, 0x02, 0x01, 0x00, 0x00, 0xd1, 0xff};
  EXPECT_EQ(a.rab_data, expected);
}

TEST(FootBotDiffusion, RegistryListsItAndChecksItsParameters) {
  const ControllerInfo* info = find_controller("footbot_diffusion");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->kind, Kind::FootBot);
  ControllerContext context;
  context.robot_id = "fb0";
  EXPECT_NO_THROW(info->make_foot_bot({{"alpha", "10"}, {"velocity", "7"}}, context));
  EXPECT_THROW(info->make_foot_bot({{"delta", "2"}}, context), ParameterError);   // above 1
  EXPECT_THROW(info->make_foot_bot({{"speed", "2"}}, context), ParameterError);   // no such parameter
}

}  // namespace
}  // namespace swarm::agent
