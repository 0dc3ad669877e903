// The spring-damper law of the thesis (eqs. 13-19) against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "robot_agent/controllers/spring_damper.hpp"

namespace swarm::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-12;

// The thesis law with every extension off.
SpringDamperParams pure_set_1() {
  SpringDamperParams params = default_spring_damper_params();
  params.drag = 0;
  params.max_speed = 0;
  params.max_turn_rate = 0;
  params.max_wheel_speed = 0;
  return params;
}

TEST(SpringDamperParams, Table31Values) {
  const SpringDamperParams one = default_spring_damper_params();
  EXPECT_EQ(one.k, 7.0);
  EXPECT_EQ(one.c, 1.0);
  EXPECT_EQ(one.lambda, 4.0);
  EXPECT_EQ(one.d0, 1.0);
  EXPECT_EQ(one.wheel_mass, 0.05);
  EXPECT_EQ(one.body_mass, 0.4);
  EXPECT_EQ(one.half_axle, 0.058);
  EXPECT_EQ(one.wheel_radius, 0.032);
  EXPECT_EQ(one.max_speed, 0.3);
  EXPECT_EQ(one.max_turn_rate, 3.0);
  EXPECT_EQ(one.max_wheel_speed, 10.0);
  const SpringDamperParams two = table_3_1_set_2_params();
  EXPECT_EQ(two.k, 15.0);
  EXPECT_EQ(two.c, 1.5);
  EXPECT_EQ(two.lambda, 4.0);
  EXPECT_EQ(two.d0, 1.0);
  // 2 m_w + m_r = 2 * 0.05 + 0.4.
  EXPECT_NEAR(drive_mass(one), 0.5, kEps);
}

// eq. (14): F = k (d - d0) + c d'.
TEST(LinkForce, StretchedPullsCompressedPushes) {
  const SpringDamperParams set_1 = default_spring_damper_params();
  EXPECT_NEAR(link_force(set_1, 1.5, 0), 3.5, kEps);   // 7 * 0.5
  EXPECT_NEAR(link_force(set_1, 0.6, 0), -2.8, kEps);  // 7 * -0.4: pushes i away from j
  EXPECT_NEAR(link_force(set_1, 1.0, 0), 0.0, kEps);   // at rest length
}

TEST(LinkForce, DamperOpposesTheRelativeSpeed) {
  const SpringDamperParams set_1 = default_spring_damper_params();
  EXPECT_NEAR(link_force(set_1, 1.2, -0.5), 0.9, kEps);  // approaching: 7 * 0.2 + 1 * -0.5
  EXPECT_NEAR(link_force(set_1, 1.0, 0.3), 0.3, kEps);   // separating at rest length: 1 * 0.3
  EXPECT_NEAR(link_force(set_1, 0.8, 0.5), -0.9, kEps);  // compressed, separating: 7 * -0.2 + 0.5
  const SpringDamperParams set_2 = table_3_1_set_2_params();
  EXPECT_NEAR(link_force(set_2, 1.2, -0.5), 2.25, kEps);  // 15 * 0.2 + 1.5 * -0.5
}

// eq. (17): F_x = sum F cos(alpha), F_y = sum F sin(alpha).
TEST(WorldForce, SumsLinkVectors) {
  // 2 N toward +x and 1 N toward +y: (2, 1).
  Eigen::Vector2d total = world_force({{2.0, 0.0}, {1.0, kPi / 2}});
  EXPECT_NEAR(total.x(), 2.0, kEps);
  EXPECT_NEAR(total.y(), 1.0, kEps);
  // 2 N at 60 degrees: (2 cos 60, 2 sin 60) = (1, sqrt 3).
  total = world_force({{2.0, kPi / 3}});
  EXPECT_NEAR(total.x(), 1.0, kEps);
  EXPECT_NEAR(total.y(), std::sqrt(3.0), kEps);
  // Two equal stretched links on opposite sides cancel; a compressed one toward +y (-2.8 N) pushes to -y.
  total = world_force({{3.5, 0.0}, {3.5, kPi}, {-2.8, kPi / 2}});
  EXPECT_NEAR(total.x(), 0.0, kEps);
  EXPECT_NEAR(total.y(), -2.8, kEps);
  // Three equal links 120 degrees apart cancel.
  total = world_force({{1.0, 0.0}, {1.0, 2 * kPi / 3}, {1.0, 4 * kPi / 3}});
  EXPECT_NEAR(total.norm(), 0.0, 1e-12);
  EXPECT_EQ(world_force({}).norm(), 0.0);
}

// eq. (18) with phi = beta - pi/2: F'_y = -F_x sin(phi) + F_y cos(phi) (forward),
//                                  F'_x =  F_x cos(phi) + F_y sin(phi) (to the right).
TEST(RobotFrame, HeadingPlusY) {
  // beta = pi/2, phi = 0: sin 0 = 0, cos 0 = 1. F = (1, 0): forward = 0, right = 1 (+x is on the right).
  RobotFrameForce f = to_robot_frame({1, 0}, kPi / 2);
  EXPECT_NEAR(f.forward, 0.0, kEps);
  EXPECT_NEAR(f.right, 1.0, kEps);
  // F = (0, 2): forward = 2, right = 0.
  f = to_robot_frame({0, 2}, kPi / 2);
  EXPECT_NEAR(f.forward, 2.0, kEps);
  EXPECT_NEAR(f.right, 0.0, kEps);
}

TEST(RobotFrame, HeadingPlusX) {
  // beta = 0, phi = -pi/2: sin = -1, cos = 0. F = (1, 0): forward = -1 * -1 = 1, right = 0.
  RobotFrameForce f = to_robot_frame({1, 0}, 0);
  EXPECT_NEAR(f.forward, 1.0, kEps);
  EXPECT_NEAR(f.right, 0.0, kEps);
  // F = (0, 1): forward = 0, right = 1 * -1 = -1: +y is on the left.
  f = to_robot_frame({0, 1}, 0);
  EXPECT_NEAR(f.forward, 0.0, kEps);
  EXPECT_NEAR(f.right, -1.0, kEps);
}

TEST(RobotFrame, HeadingMinusXAndMinusY) {
  // beta = pi, phi = pi/2: sin = 1, cos = 0. F = (1, 0): forward = -1 (behind). F = (0, 1): right = 1.
  EXPECT_NEAR(to_robot_frame({1, 0}, kPi).forward, -1.0, kEps);
  EXPECT_NEAR(to_robot_frame({0, 1}, kPi).right, 1.0, kEps);
  // beta = -pi/2, phi = -pi: sin = 0, cos = -1. F = (1, 0): forward = 0, right = -1 (facing -y, +x is left).
  const RobotFrameForce f = to_robot_frame({1, 0}, -kPi / 2);
  EXPECT_NEAR(f.forward, 0.0, kEps);
  EXPECT_NEAR(f.right, -1.0, kEps);
}

TEST(RobotFrame, Diagonal) {
  // beta = pi/4, phi = -pi/4: sin = -sqrt2/2, cos = sqrt2/2. F = (1, 1): forward = sqrt2/2 + sqrt2/2 = sqrt2,
  // right = sqrt2/2 - sqrt2/2 = 0: the force is straight ahead.
  RobotFrameForce f = to_robot_frame({1, 1}, kPi / 4);
  EXPECT_NEAR(f.forward, std::sqrt(2.0), kEps);
  EXPECT_NEAR(f.right, 0.0, kEps);
  // beta = pi/6, phi = -pi/3: sin = -sqrt3/2, cos = 1/2. F = (2, 0): forward = 2 sqrt3/2 = sqrt3,
  // right = 2 * 1/2 = 1 (the force is 30 degrees to the right of the heading).
  f = to_robot_frame({2, 0}, kPi / 6);
  EXPECT_NEAR(f.forward, std::sqrt(3.0), kEps);
  EXPECT_NEAR(f.right, 1.0, kEps);
}

TEST(RobotFrame, IsARotation) {
  for (double beta = -3.0; beta <= 3.0; beta += 0.37) {
    const Eigen::Vector2d force(0.7, -1.9);
    const RobotFrameForce f = to_robot_frame(force, beta);
    EXPECT_NEAR(std::hypot(f.forward, f.right), force.norm(), 1e-12);
    // Forward is the projection on the heading (cos beta, sin beta); right on (sin beta, -cos beta).
    EXPECT_NEAR(f.forward, force.x() * std::cos(beta) + force.y() * std::sin(beta), 1e-12);
    EXPECT_NEAR(f.right, force.x() * std::sin(beta) - force.y() * std::cos(beta), 1e-12);
  }
}

TEST(RobotFrame, PrintedFirstLineIsTheForwardComponent) {
  // The thesis prints F'_x = -F_x sin(phi) + F_y cos(phi): that expression is what we call forward.
  const double beta = 0.8, phi = beta - kPi / 2;
  const Eigen::Vector2d force(1.3, 0.4);
  EXPECT_NEAR(to_robot_frame(force, beta).forward, -force.x() * std::sin(phi) + force.y() * std::cos(phi), kEps);
  EXPECT_NEAR(to_robot_frame(force, beta).right, force.x() * std::cos(phi) + force.y() * std::sin(phi), kEps);
}

// eq. (19): beta' = -lambda F'_x.
TEST(TurnRate, TurnsTowardTheForce) {
  const SpringDamperParams pure = pure_set_1();
  // beta = pi/2 and a force along +x: F'_x = +1 (right), beta' = -4 < 0: clockwise, toward +x.
  EXPECT_NEAR(turn_rate(pure, to_robot_frame({1, 0}, kPi / 2).right), -4.0, kEps);
  // beta = 0 and a force along +y: F'_x = -1 (left), beta' = +4: counter-clockwise, toward +y.
  EXPECT_NEAR(turn_rate(pure, to_robot_frame({0, 1}, 0).right), 4.0, kEps);
  EXPECT_NEAR(turn_rate(pure, -0.25), 1.0, kEps);
}

TEST(TurnRate, ClampedToMaxTurnRate) {
  const SpringDamperParams params = default_spring_damper_params();
  EXPECT_NEAR(turn_rate(params, 0.5), -2.0, kEps);  // within the 3 rad/s limit
  EXPECT_NEAR(turn_rate(params, 1.0), -3.0, kEps);  // -4 clamped
  EXPECT_NEAR(turn_rate(params, -10.0), 3.0, kEps);
}

// eq. (19): v_A += dt F'_y / (2 m_w + m_r), explicit Euler.
TEST(IntegrateSpeed, PureLawIntegratesTheForce) {
  const SpringDamperParams pure = pure_set_1();
  // 1 N on 0.5 kg for 0.1 s: +0.2 m/s.
  EXPECT_NEAR(integrate_speed(pure, 0.0, 1.0, 0.1), 0.2, kEps);
  // 0.5 N for 10 steps of 0.1 s: 1 m/s, and no drag: it keeps it with no force.
  double speed = 0;
  for (int i = 0; i < 10; ++i) speed = integrate_speed(pure, speed, 0.5, 0.1);
  EXPECT_NEAR(speed, 1.0, 1e-12);
  EXPECT_NEAR(integrate_speed(pure, speed, 0.0, 0.1), 1.0, 1e-12);
  EXPECT_NEAR(integrate_speed(pure, 0.0, -1.0, 0.1), -0.2, kEps);  // backwards
}

TEST(IntegrateSpeed, DragAndLimit) {
  SpringDamperParams params = pure_set_1();
  params.drag = 4.0;
  // v = 0.2, F = 1: a = 1 / 0.5 - 4 * 0.2 = 1.2, v = 0.2 + 0.1 * 1.2 = 0.32.
  EXPECT_NEAR(integrate_speed(params, 0.2, 1.0, 0.1), 0.32, kEps);
  // With no force the speed decays: 0.2 - 0.1 * 4 * 0.2 = 0.12.
  EXPECT_NEAR(integrate_speed(params, 0.2, 0.0, 0.1), 0.12, kEps);
  // Steady state F / (m drag) = 1 / (0.5 * 4) = 0.5 m/s.
  double speed = 0;
  for (int i = 0; i < 500; ++i) speed = integrate_speed(params, speed, 1.0, 0.1);
  EXPECT_NEAR(speed, 0.5, 1e-9);
  // The 0.3 m/s limit of the defaults, both ways.
  params.max_speed = 0.3;
  EXPECT_NEAR(integrate_speed(params, 0.2, 1.0, 0.1), 0.3, kEps);
  EXPECT_NEAR(integrate_speed(params, -0.2, -1.0, 0.1), -0.3, kEps);
}

// eq. (13): alpha_1' = v/r + beta' l/r (right wheel), alpha_2' = v/r - beta' l/r (left wheel).
TEST(WheelSpeeds, Eq13) {
  const SpringDamperParams pure = pure_set_1();
  // v = 0.1, beta' = 0.5: v/r = 0.1/0.032 = 3.125, beta' l/r = 0.5 * 0.058/0.032 = 0.90625.
  const WheelSpeeds wheels = wheel_speeds(pure, 0.1, 0.5);
  EXPECT_NEAR(wheels.right, 4.03125, kEps);  // alpha_1'
  EXPECT_NEAR(wheels.left, 2.21875, kEps);   // alpha_2'
  // Back through eq. (5): r/2 (a1 + a2) = 0.016 * 6.25 = 0.1, r/(2l) (a1 - a2) = 0.032/0.116 * 1.8125 = 0.5.
  EXPECT_NEAR(0.032 / 2 * (wheels.left + wheels.right), 0.1, kEps);
  EXPECT_NEAR(0.032 / (2 * 0.058) * (wheels.right - wheels.left), 0.5, kEps);
  // Straight: both v/r. Turning on the spot: opposite.
  EXPECT_NEAR(wheel_speeds(pure, 0.2, 0).left, 6.25, kEps);
  EXPECT_NEAR(wheel_speeds(pure, 0.2, 0).right, 6.25, kEps);
  // Clockwise on the spot (beta' = -1): the left wheel forward, the right wheel backward.
  EXPECT_NEAR(wheel_speeds(pure, 0, -1).left, 1.8125, kEps);
  EXPECT_NEAR(wheel_speeds(pure, 0, -1).right, -1.8125, kEps);
}

TEST(SaturateWheels, ScalesSpeedAndTurnTogether) {
  const SpringDamperParams params = default_spring_damper_params();
  // v = 0.3, beta' = 3: v/r = 9.375, beta' l/r = 5.4375 -> alpha_1' (right) 14.8125 > 10: scale 10 / 14.8125.
  const BodyVelocity limited = saturate_wheels(params, {0.3, 3.0});
  const double scale = 10.0 / 14.8125;
  EXPECT_NEAR(limited.speed, 0.3 * scale, kEps);
  EXPECT_NEAR(limited.yaw_rate, 3.0 * scale, kEps);
  EXPECT_NEAR(limited.yaw_rate / limited.speed, 10.0, kEps);  // same curvature
  const WheelSpeeds wheels = wheel_speeds(params, limited.speed, limited.yaw_rate);
  EXPECT_NEAR(wheels.right, 10.0, 1e-12);
  EXPECT_NEAR(wheels.left, 3.9375 * scale, 1e-12);
  // Within the limit nothing changes; 0 disables the limit.
  EXPECT_EQ(saturate_wheels(params, {0.1, 0.5}).speed, 0.1);
  EXPECT_EQ(saturate_wheels(pure_set_1(), {0.3, 3.0}).yaw_rate, 3.0);
}

TEST(SpringDamperDrive, ChainsTheEquations) {
  SpringDamperDrive drive(default_spring_damper_params());
  // beta = pi/2, 1 N toward +x: F'_x = 1, F'_y = 0; beta' = -4 -> -3; v stays 0; clockwise on the spot:
  // alpha_1' (right) = -3 * 0.058/0.032 = -5.4375, alpha_2' (left) = +5.4375.
  DriveCommand command = drive.step({1, 0}, kPi / 2, 0.1);
  EXPECT_NEAR(command.force.right, 1.0, kEps);
  EXPECT_NEAR(command.velocity.speed, 0.0, kEps);
  EXPECT_NEAR(command.velocity.yaw_rate, -3.0, kEps);
  EXPECT_NEAR(command.wheels.left, 5.4375, kEps);
  EXPECT_NEAR(command.wheels.right, -5.4375, kEps);
  // 0.5 N ahead: v = 0.1 * 0.5 / 0.5 = 0.1, then with drag 4: 0.1 + 0.1 * (1 - 0.4) = 0.16.
  command = drive.step({0, 0.5}, kPi / 2, 0.1);
  EXPECT_NEAR(command.velocity.speed, 0.1, kEps);
  EXPECT_NEAR(command.velocity.yaw_rate, 0.0, kEps);
  command = drive.step({0, 0.5}, kPi / 2, 0.1);
  EXPECT_NEAR(command.velocity.speed, 0.16, kEps);
  EXPECT_NEAR(drive.speed(), 0.16, kEps);
  drive.reset();
  EXPECT_EQ(drive.speed(), 0.0);
}

TEST(SpringDamperDrive, StoresTheWheelLimitedSpeed) {
  // No wind-up: after the wheel limit slowed the robot, the integrator continues from the slower speed.
  SpringDamperParams params = default_spring_damper_params();
  params.drag = 0;
  SpringDamperDrive drive(params);
  // A force ahead and to the right: v -> 0.3 (limit), beta' -> -3 (limit), wheels over 10 -> both scaled.
  const DriveCommand command = drive.step({10, 10}, kPi / 2, 0.1);
  EXPECT_NEAR(command.velocity.speed, 0.3 * 10.0 / 14.8125, kEps);
  EXPECT_NEAR(drive.speed(), command.velocity.speed, kEps);
}

TEST(SpringDamperDrive, SameInputsSameOutputs) {
  SpringDamperDrive a(default_spring_damper_params());
  SpringDamperDrive b(default_spring_damper_params());
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d force(std::sin(i * 0.3), std::cos(i * 0.7));
    const DriveCommand ca = a.step(force, 0.1 * i, 0.1);
    const DriveCommand cb = b.step(force, 0.1 * i, 0.1);
    EXPECT_EQ(ca.wheels.left, cb.wheels.left);
    EXPECT_EQ(ca.wheels.right, cb.wheels.right);
  }
}

}  // namespace
}  // namespace swarm::agent
