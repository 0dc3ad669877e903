// Tests world/models/foot_bot_drive.cpp: eqs. (5), (10)-(12) with the Table 3.1 parameters.
#include "world/models/foot_bot_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace swarm::world {
namespace {

constexpr double kDt = 0.01;  // physics sub-step: 10 per 0.1 s tick

// Table 3.1 derived numbers used below (hand arithmetic):
//   a1 = (2 m_w + m_r) (r/2)^2 = (0.1 + 0.4) * 0.016^2 = 0.5 * 0.000256 = 1.28e-4
//   a2 = (2 m_w l^2 + 2 I_xw + I_zr) r / (2 l) = (0.1 * 0.003364 + 0.02 + 0.08) * 0.032 / 0.116
//      = 0.1003364 * 0.27586206897 = 0.027679006897
//   a3 = I_zw = 0.03,  a4 = a5 = N f = 22 * 0.004 = 0.088
//   forward mode (equal speeds):   J_forward = M11 + M12 = 2 a1 + a3 = 0.030256
//   turning mode (opposite speeds): J_turn  = M11 - M12 = 2 a2 + a3 = 0.085358013793
constexpr double kA1 = 1.28e-4;
constexpr double kA2 = 0.027679006897;
constexpr double kFriction = 0.088;
constexpr double kForwardInertia = 0.030256;
constexpr double kTurnInertia = 0.085358013793;

TEST(FootBotDrive, CoefficientsOfEq12FromTable31) {
  const DriveCoefficients a = drive_coefficients(default_foot_bot_drive());
  EXPECT_NEAR(a.a1, kA1, 1e-15);
  EXPECT_NEAR(a.a2, kA2, 1e-11);
  EXPECT_DOUBLE_EQ(a.a3, 0.03);
  EXPECT_DOUBLE_EQ(a.a4, kFriction);
  EXPECT_DOUBLE_EQ(a.a5, kFriction);
  // eq. (11): M11 = a1 + a2 + a3 = 0.000128 + 0.027679006897 + 0.03 = 0.057807006897,
  //           M12 = a1 - a2 = 0.000128 - 0.027679006897 = -0.027551006897
  EXPECT_NEAR(a.a1 + a.a2 + a.a3, 0.057807006897, 1e-11);
  EXPECT_NEAR(a.a1 - a.a2, -0.027551006897, 1e-11);
}

TEST(FootBotDrive, ChassisVelocityIsEq5) {
  const FootBotDriveParams p = default_foot_bot_drive();
  // Wheel 1 (alpha_1') is the right wheel. left 3, right 5:
  // v_A = r/2 (5 + 3) = 0.016 * 8 = 0.128 m/s; beta' = r/(2l) (5 - 3) = 0.032 / 0.116 * 2 = 0.551724 rad/s (CCW)
  const ChassisVelocity v = chassis_velocity(p, {3.0, 5.0});
  EXPECT_NEAR(v.forward, 0.128, 1e-12);
  EXPECT_NEAR(v.yaw_rate, 0.5517241379, 1e-9);
  // Equal and opposite, left faster: no forward speed, beta' = 0.032 / 0.116 * (-4) = -1.103448 rad/s (CW).
  const ChassisVelocity spin = chassis_velocity(p, {2.0, -2.0});
  EXPECT_NEAR(spin.forward, 0.0, 1e-15);
  EXPECT_NEAR(spin.yaw_rate, -1.1034482759, 1e-9);
}

TEST(FootBotDrive, StepResponseFromRestIsMonotonicAndSettlesAtTheDocumentedError) {
  const FootBotDriveParams p = default_foot_bot_drive();
  WheelSpeeds w;
  double previous = 0;
  double time_to_95 = -1;
  for (int k = 1; k <= 100; ++k) {
    w = step_wheels(p, w, {5.0, 5.0}, kDt);
    EXPECT_DOUBLE_EQ(w.left, w.right);
    EXPECT_GE(w.left, previous);  // monotonic, no overshoot
    previous = w.left;
    if (time_to_95 < 0 && w.left >= 0.95 * 5.0) time_to_95 = k * kDt;
    if (k == 1) {
      // Saturated motors (2 * 5 > 1 N m): w' = (max_torque - a4) / J_forward = 0.912 / 0.030256
      // = 30.1428 rad/s^2, so 0.301428 rad/s after 0.01 s.
      EXPECT_NEAR(w.left, 0.912 / kForwardInertia * kDt, 1e-9);
    }
  }
  // Saturated up to 4.5 rad/s (error 0.5 rad/s = max_torque / motor_gain): 4.5 / 30.14 = 0.149 s, then the
  // linear loop (time constant J_forward / motor_gain = 0.0151 s): 95 % at 0.16 s.
  EXPECT_NEAR(time_to_95, 0.16, 1e-9);
  // Steady state of the P loop: motor_gain (5 - w) = a4 -> w = 5 - 0.088 / 2 = 4.956 rad/s.
  EXPECT_NEAR(w.left, 4.956, 1e-9);
  EXPECT_NEAR(w.right, 4.956, 1e-9);
}

TEST(FootBotDrive, EqualAndOppositeCommandsTurnInPlace) {
  const FootBotDriveParams p = default_foot_bot_drive();
  WheelSpeeds w;
  double time_to_95 = -1;
  for (int k = 1; k <= 100; ++k) {
    w = step_wheels(p, w, {5.0, -5.0}, kDt);
    EXPECT_DOUBLE_EQ(w.left, -w.right);
    EXPECT_NEAR(chassis_velocity(p, w).forward, 0.0, 1e-15);
    if (k == 1) {
      // Turning mode: w' = 0.912 / J_turn = 0.912 / 0.085358 = 10.6844 rad/s^2.
      EXPECT_NEAR(w.left, 0.912 / kTurnInertia * kDt, 1e-9);
    }
    if (time_to_95 < 0 && w.left >= 0.95 * 5.0) time_to_95 = k * kDt;
  }
  // 4.5 / 10.68 = 0.42 s saturated, then time constant J_turn / motor_gain = 0.0427 s: 95 % at 0.46 s.
  EXPECT_NEAR(time_to_95, 0.46, 1e-9);
  EXPECT_NEAR(w.left, 4.956, 1e-6);
  // Yaw rate at steady state: r / (2l) * (right - left) = 0.27586 * (-9.912) = -2.734345 rad/s: left wheel
  // forward, right wheel backward turns clockwise.
  EXPECT_NEAR(chassis_velocity(p, w).yaw_rate, -2.7343448276, 1e-6);
}

TEST(FootBotDrive, TorqueLimitBoundsTheAcceleration) {
  const FootBotDriveParams p = default_foot_bot_drive();
  // A command twice as large accelerates no faster: the motors are already at max_torque.
  const WheelSpeeds a = step_wheels(p, {}, {5.0, 5.0}, kDt);
  const WheelSpeeds b = step_wheels(p, {}, {10.0, 10.0}, kDt);
  EXPECT_DOUBLE_EQ(a.left, b.left);
  // Any command sequence: the mode accelerations (w1' +- w2') / 2 never exceed M^-1 applied to the largest
  // torque the wheels can see, |U| + |F| <= max_torque + a4 = 1.088 N m:
  //   forward mode <= 1.088 / 0.030256 = 35.96 rad/s^2, turning mode <= 1.088 / 0.085358 = 12.75 rad/s^2.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> command(-12.0, 12.0);
  WheelSpeeds w;
  for (int k = 0; k < 2000; ++k) {
    const WheelSpeeds next = step_wheels(p, w, {command(rng), command(rng)}, kDt);
    const double forward_accel = ((next.left + next.right) - (w.left + w.right)) / 2 / kDt;
    const double turn_accel = ((next.left - next.right) - (w.left - w.right)) / 2 / kDt;
    EXPECT_LE(std::abs(forward_accel), (p.max_torque + kFriction) / kForwardInertia + 1e-9);
    EXPECT_LE(std::abs(turn_accel), (p.max_torque + kFriction) / kTurnInertia + 1e-9);
    // Commands are clamped to +-max_wheel_speed = 10 rad/s.
    EXPECT_LE(std::abs(next.left), p.max_wheel_speed);
    EXPECT_LE(std::abs(next.right), p.max_wheel_speed);
    w = next;
  }
}

TEST(FootBotDrive, WheelAtRestStaysAtRestBelowFriction) {
  const FootBotDriveParams p = default_foot_bot_drive();
  // motor_gain * 0.04 = 0.08 N m <= a4 = 0.088 N m: the motors cannot beat rolling friction.
  WheelSpeeds w;
  for (int k = 0; k < 100; ++k) w = step_wheels(p, w, {0.04, -0.04}, kDt);
  EXPECT_EQ(w.left, 0.0);
  EXPECT_EQ(w.right, 0.0);
  // One wheel commanded just below friction, the other at rest: nothing moves either.
  for (int k = 0; k < 100; ++k) w = step_wheels(p, w, {0.0, 0.043}, kDt);
  EXPECT_EQ(w.left, 0.0);
  EXPECT_EQ(w.right, 0.0);
  // Just above friction it breaks away and settles at 0.05 - 0.044 = 0.006 rad/s.
  for (int k = 0; k < 200; ++k) w = step_wheels(p, w, {0.05, 0.05}, kDt);
  EXPECT_NEAR(w.left, 0.006, 1e-9);
  EXPECT_NEAR(w.right, 0.006, 1e-9);
}

TEST(FootBotDrive, StoppingWheelEndsExactlyAtZeroWithoutChattering) {
  const FootBotDriveParams p = default_foot_bot_drive();
  WheelSpeeds w{4.956, 4.956};
  bool reached_zero = false;
  for (int k = 0; k < 200; ++k) {
    w = step_wheels(p, w, {0.0, 0.0}, kDt);
    EXPECT_GE(w.left, 0.0);  // never crosses zero
    EXPECT_GE(w.right, 0.0);
    if (reached_zero) {
      EXPECT_EQ(w.left, 0.0);  // and once stopped, stays stopped
      EXPECT_EQ(w.right, 0.0);
    }
    reached_zero = w.left == 0.0 && w.right == 0.0;
  }
  EXPECT_TRUE(reached_zero);
}

TEST(FootBotDrive, DrivenWheelDragsTheOtherThroughTheCoupling) {
  // M12 = a1 - a2 < 0: driving only the right wheel pushes the chassis forward, which rolls the left wheel
  // forward too (its friction 0.088 N m is smaller than the coupling torque). From rest with U = (0, 1):
  //   left sticking would need friction -M12 * w2' = 0.027551 * (0.912 / 0.057807) = 0.4347 > 0.088,
  //   so both slide: w' = M^-1 (-0.088, 0.912), det = 0.057807^2 - 0.027551^2 = 0.0025826,
  //   w1' = (0.057807 * -0.088 + 0.027551 * 0.912) / det = 7.757 rad/s^2,
  //   w2' = (0.057807 * 0.912 + 0.027551 * -0.088) / det = 19.475 rad/s^2.
  const FootBotDriveParams p = default_foot_bot_drive();
  const double h = kDt / 3;  // the step is integrated in 3 sub-steps of 1/300 s
  const WheelSpeeds w = step_wheels(p, {}, {0.0, 5.0}, h);
  EXPECT_NEAR(w.left / h, 7.757, 0.01);
  EXPECT_NEAR(w.right / h, 19.475, 0.01);
}

TEST(FootBotDrive, LargeTimeStepsStayStable) {
  // The step sub-divides itself, so even one 0.1 s call (a whole tick) converges without oscillating.
  const FootBotDriveParams p = default_foot_bot_drive();
  WheelSpeeds w;
  double previous = 0;
  for (int k = 0; k < 10; ++k) {
    w = step_wheels(p, w, {5.0, 5.0}, 0.1);
    EXPECT_GE(w.left, previous);
    previous = w.left;
  }
  EXPECT_NEAR(w.left, 4.956, 1e-9);
}

}  // namespace
}  // namespace swarm::world
