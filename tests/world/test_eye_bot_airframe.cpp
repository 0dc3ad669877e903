// Tests world/models/eye_bot_airframe.cpp: flight states, tracking response, limits, floor, separation.
#include "world/models/eye_bot_airframe.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace swarm::world {
namespace {

constexpr double kDt = 0.01;

AirframeSetpoint go_to(double x, double y, double z) {
  AirframeSetpoint s;
  s.mode = AirframeMode::GoTo;
  s.position = {x, y, z};
  return s;
}

AirframeState flying_at(double x, double y, double z) {
  AirframeState s;
  s.position = {x, y, z};
  s.flight_state = AirframeFlightState::Flying;
  return s;
}

TEST(EyeBotAirframe, LandedWithoutATakeOffSetpointDoesNotMove) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s;
  s.position = {1.0, 2.0, 0.0};
  AirframeSetpoint hold;  // Hold: keeps where it is, on the floor
  for (int k = 0; k < 100; ++k) step_airframe(p, hold, kDt, s);
  EXPECT_EQ(s.flight_state, AirframeFlightState::Landed);
  EXPECT_EQ(s.position, Eigen::Vector3d(1.0, 2.0, 0.0));
  EXPECT_EQ(s.velocity, Eigen::Vector3d::Zero());
  // A GoTo below takeoff_altitude (0.05 m) does not take off either.
  for (int k = 0; k < 100; ++k) step_airframe(p, go_to(3.0, 2.0, 0.04), kDt, s);
  EXPECT_EQ(s.flight_state, AirframeFlightState::Landed);
  EXPECT_EQ(s.position, Eigen::Vector3d(1.0, 2.0, 0.0));
}

TEST(EyeBotAirframe, TakeOffToThreeMetresSettlesWithASmallOvershoot) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s;
  double highest = 0;
  double settled_at = -1;  // first time after which z stays within 3.0 +- 0.05
  bool saw_taking_off = false;
  for (int k = 1; k <= 1000; ++k) {
    step_airframe(p, go_to(0, 0, 3.0), kDt, s);
    saw_taking_off = saw_taking_off || s.flight_state == AirframeFlightState::TakingOff;
    highest = std::max(highest, s.position.z());
    EXPECT_LE(std::abs(s.velocity.z()), p.max_vertical_speed + 1e-12);
    if (std::abs(s.position.z() - 3.0) <= 0.05) {
      if (settled_at < 0) settled_at = k * kDt;
    } else {
      settled_at = -1;
    }
  }
  EXPECT_TRUE(saw_taking_off);
  EXPECT_EQ(s.flight_state, AirframeFlightState::Flying);
  // Climb at max_vertical_speed (1 m/s) until 0.67 m below (altitude_gain 1.5), then the linear loop
  // s^2 + 4 s + 6 (damping ratio 0.82). Measured: within 0.05 m from 3.57 s on, highest point 3.0099 m.
  EXPECT_GT(settled_at, 3.0);
  EXPECT_LT(settled_at, 3.7);
  EXPECT_LT(highest - 3.0, 0.012);
  EXPECT_NEAR(s.position.z(), 3.0, 1e-4);
  EXPECT_NEAR(s.position.x(), 0.0, 1e-12);
}

TEST(EyeBotAirframe, HorizontalStepOfOneMetre) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s = flying_at(0, 0, 3.0);
  double farthest = 0, fastest = 0;
  double settled_at = -1;
  for (int k = 1; k <= 1000; ++k) {
    step_airframe(p, go_to(1.0, 0, 3.0), kDt, s);
    farthest = std::max(farthest, s.position.x());
    fastest = std::max(fastest, s.velocity.head<2>().norm());
    if (std::abs(s.position.x() - 1.0) <= 0.05) {
      if (settled_at < 0) settled_at = k * kDt;
    } else {
      settled_at = -1;
    }
  }
  // Measured: within 0.05 m from 1.63 s on, overshoot 0.0042 m (bound 0.01 m), altitude held.
  EXPECT_GT(settled_at, 1.5);
  EXPECT_LT(settled_at, 1.75);
  EXPECT_LT(farthest - 1.0, 0.01);
  EXPECT_LE(fastest, p.max_horizontal_speed + 1e-12);
  EXPECT_NEAR(s.position.x(), 1.0, 1e-4);
  EXPECT_NEAR(s.position.z(), 3.0, 1e-9);
}

TEST(EyeBotAirframe, SpeedAndTiltLimitsHold) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s = flying_at(0, 0, 3.0);
  // A far diagonal target: speed is clamped by the norm, not per axis.
  double fastest = 0, most_tilted = 0;
  for (int k = 0; k < 1000; ++k) {
    step_airframe(p, go_to(20.0, 20.0, 6.0), kDt, s);
    fastest = std::max(fastest, s.velocity.head<2>().norm());
    most_tilted = std::max(most_tilted, s.tilt.norm());
    EXPECT_LE(s.velocity.z(), p.max_vertical_speed + 1e-12);
  }
  EXPECT_NEAR(fastest, p.max_horizontal_speed, 1e-9);  // reached, never exceeded
  // Reversing from -1 to +1 m/s in Velocity mode asks velocity_gain * 2 = 6 m/s^2, beyond
  // g tan(max_tilt) = 9.81 * tan(0.35) = 3.5818 m/s^2: the tilt saturates at max_tilt.
  AirframeSetpoint reverse;
  reverse.mode = AirframeMode::Velocity;
  reverse.position = {0, 0, 3.0};
  reverse.velocity = {-1.0, 0};
  for (int k = 0; k < 500; ++k) step_airframe(p, reverse, kDt, s);
  EXPECT_NEAR(s.velocity.x(), -1.0, 1e-6);
  reverse.velocity = {1.0, 0};
  double largest_acceleration = 0;
  for (int k = 0; k < 300; ++k) {
    const double vx = s.velocity.x();
    step_airframe(p, reverse, kDt, s);
    most_tilted = std::max(most_tilted, s.tilt.norm());
    largest_acceleration = std::max(largest_acceleration, std::abs(s.velocity.x() - vx) / kDt);
  }
  EXPECT_LE(most_tilted, p.max_tilt + 1e-12);
  // Unclamped, the tilt would head for atan(6 / 9.81) = 0.549 rad; with the 0.15 s lag it peaks at 0.3226.
  EXPECT_GT(most_tilted, 0.32);
  EXPECT_LE(largest_acceleration, 9.81 * std::tan(0.35) + 1e-9);
  EXPECT_NEAR(s.velocity.x(), 1.0, 1e-6);

  // With a fast attitude loop (0.01 s) the tilt reaches the limit and stays there while saturated.
  EyeBotAirframeParams fast = p;
  fast.attitude_time_constant = 0.01;
  AirframeState f = flying_at(0, 0, 3.0);
  f.velocity = {-1.0, 0, 0};
  most_tilted = 0;
  for (int k = 0; k < 300; ++k) {
    step_airframe(fast, reverse, kDt, f);
    most_tilted = std::max(most_tilted, f.tilt.norm());
  }
  EXPECT_NEAR(most_tilted, fast.max_tilt, 1e-3);
  EXPECT_LE(most_tilted, fast.max_tilt + 1e-12);
}

TEST(EyeBotAirframe, VelocityModeHoldsTheAltitudeOfItsSetpoint) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s = flying_at(0, 0, 2.0);
  AirframeSetpoint cruise;
  cruise.mode = AirframeMode::Velocity;
  cruise.position = {0, 0, 2.5};
  cruise.velocity = {0.0, 0.5};
  for (int k = 0; k < 1000; ++k) step_airframe(p, cruise, kDt, s);
  EXPECT_NEAR(s.velocity.y(), 0.5, 1e-6);
  EXPECT_NEAR(s.velocity.x(), 0.0, 1e-12);
  EXPECT_NEAR(s.position.z(), 2.5, 1e-4);
}

TEST(EyeBotAirframe, HoldKeepsThePositionWhereHoldBegan) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s = flying_at(0, 0, 3.0);
  for (int k = 0; k < 50; ++k) step_airframe(p, go_to(5.0, 0, 3.0), kDt, s);  // moving at speed
  const double x_at_hold = s.position.x();
  ASSERT_GT(s.velocity.x(), 0.3);
  AirframeSetpoint hold;
  hold.position = {-7.0, -7.0, 9.0};  // ignored in Hold
  for (int k = 0; k < 1000; ++k) step_airframe(p, hold, kDt, s);
  EXPECT_TRUE(s.holding);
  EXPECT_NEAR(s.hold_position.x(), x_at_hold, 1e-12);
  EXPECT_NEAR(s.position.x(), x_at_hold, 1e-3);
  EXPECT_NEAR(s.position.z(), 3.0, 1e-3);
  EXPECT_NEAR(s.velocity.norm(), 0.0, 1e-3);
}

TEST(EyeBotAirframe, LandReturnsToTheFloorAndStopsTheMotors) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s = flying_at(1.0, -1.0, 3.0);
  AirframeSetpoint land;
  land.mode = AirframeMode::Land;
  bool saw_landing = false;
  double landed_at = -1;
  for (int k = 1; k <= 2000 && landed_at < 0; ++k) {
    step_airframe(p, land, kDt, s);
    saw_landing = saw_landing || s.flight_state == AirframeFlightState::Landing;
    EXPECT_GE(s.velocity.z(), -p.landing_speed - 1e-9);  // gentle descent
    if (s.flight_state == AirframeFlightState::Landed) landed_at = k * kDt;
  }
  EXPECT_TRUE(saw_landing);
  // 3 m at 0.3 m/s: about 10 s.
  EXPECT_GT(landed_at, 9.8);
  EXPECT_LT(landed_at, 10.4);
  EXPECT_EQ(s.position.z(), 0.0);
  EXPECT_EQ(s.velocity, Eigen::Vector3d::Zero());
  EXPECT_NEAR(s.position.x(), 1.0, 1e-9);
  EXPECT_NEAR(s.position.y(), -1.0, 1e-9);
  // Landed with motors off: nothing moves while Land stays commanded.
  const Eigen::Vector3d rest = s.position;
  for (int k = 0; k < 100; ++k) step_airframe(p, land, kDt, s);
  EXPECT_EQ(s.position, rest);
  EXPECT_EQ(s.flight_state, AirframeFlightState::Landed);
}

TEST(EyeBotAirframe, FloorIsNeverCrossed) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s = flying_at(0, 0, 0.5);
  s.velocity = {0, 0, -1.0};
  for (int k = 0; k < 500; ++k) {
    step_airframe(p, go_to(0, 0, -2.0), kDt, s);  // a target below the floor
    EXPECT_GE(s.position.z(), 0.0);
  }
  EXPECT_EQ(s.position.z(), 0.0);
  EXPECT_EQ(s.velocity.z(), 0.0);
}

TEST(EyeBotAirframe, YawTurnsTheShortWayAtABoundedRate) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  AirframeState s = flying_at(0, 0, 1.0);
  s.yaw = 3.0;
  AirframeSetpoint hold;
  hold.yaw = -3.0;  // 0.283 rad away through +-pi, not 6 rad the long way
  double previous = s.yaw;
  for (int k = 0; k < 1000; ++k) {
    step_airframe(p, hold, kDt, s);
    const double change = std::remainder(s.yaw - previous, 2 * M_PI);
    EXPECT_GE(change, -1e-12);  // always counter-clockwise
    EXPECT_LE(change, p.max_yaw_rate * kDt + 1e-12);
    previous = s.yaw;
  }
  EXPECT_NEAR(s.yaw, -3.0, 1e-6);
}

TEST(EyeBotAirframe, TwoAirframesSentToTheSamePointEndApart) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  std::vector<AirframeState> s{flying_at(-1.0, 0.1, 2.0), flying_at(1.0, -0.1, 2.0)};
  for (int k = 0; k < 1000; ++k) {
    for (auto& one : s) step_airframe(p, go_to(0, 0, 2.0), kDt, one);
    separate_airframes(p, s.data(), s.size());
    EXPECT_GE((s[0].position - s[1].position).norm(), 2 * p.radius - 1e-9);
  }
  // Pushed symmetrically: the midpoint is the common target.
  EXPECT_NEAR((s[0].position - s[1].position).norm(), 2 * p.radius, 1e-6);
  EXPECT_NEAR(((s[0].position + s[1].position) / 2 - Eigen::Vector3d(0, 0, 2.0)).norm(), 0.0, 1e-6);
}

TEST(EyeBotAirframe, SeparationPushesSymmetricallyAndRemovesTheApproach) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  // 0.3 m apart on a diagonal in 3D (overlap 0.5 - 0.3 = 0.2 m), closing at 1 m/s along the line.
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 1, 1).normalized();
  std::vector<AirframeState> s{flying_at(0, 0, 1), flying_at(0, 0, 1)};
  s[1].position += 0.3 * axis;
  s[0].velocity = 0.5 * axis + Eigen::Vector3d(0, 0, 0.2);  // plus a common vertical part, kept
  s[1].velocity = -0.5 * axis + Eigen::Vector3d(0, 0, 0.2);
  separate_airframes(p, s.data(), s.size());
  // Each moves 0.1 m away along the axis.
  EXPECT_NEAR((s[0].position - (Eigen::Vector3d(0, 0, 1) - 0.1 * axis)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s[1].position - (Eigen::Vector3d(0, 0, 1) + 0.4 * axis)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s[1].velocity - s[0].velocity).dot(axis), 0.0, 1e-12);
  EXPECT_NEAR((s[0].velocity - Eigen::Vector3d(0, 0, 0.2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s[1].velocity - Eigen::Vector3d(0, 0, 0.2)).norm(), 0.0, 1e-12);
  // Separating velocities are left alone.
  std::vector<AirframeState> leaving{flying_at(0, 0, 1), flying_at(0.2, 0, 1)};
  leaving[0].velocity = {-0.3, 0, 0};
  separate_airframes(p, leaving.data(), leaving.size());
  EXPECT_EQ(leaving[0].velocity, Eigen::Vector3d(-0.3, 0, 0));
  EXPECT_NEAR(leaving[1].position.x() - leaving[0].position.x(), 0.5, 1e-12);
}

TEST(EyeBotAirframe, LandedAirframeIsNotPushed) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  std::vector<AirframeState> s(2);
  s[0].position = {0, 0, 0};  // Landed
  s[1] = flying_at(0.3, 0, 0.0);
  separate_airframes(p, s.data(), s.size());
  EXPECT_EQ(s[0].position, Eigen::Vector3d(0, 0, 0));
  EXPECT_NEAR(s[1].position.x(), 0.5, 1e-12);
}

TEST(EyeBotAirframe, SeparationOfACrowdIsDeterministicAndLeavesNoOverlapOfSeparatedPairs) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-4.0, 4.0), height(1.0, 3.0);
  std::vector<AirframeState> crowd;
  for (int i = 0; i < 200; ++i) crowd.push_back(flying_at(coordinate(rng), coordinate(rng), height(rng)));
  std::vector<AirframeState> again = crowd;
  separate_airframes(p, crowd.data(), crowd.size());
  separate_airframes(p, again.data(), again.size());
  for (std::size_t i = 0; i < crowd.size(); ++i) EXPECT_EQ(crowd[i].position, again[i].position);
  // Repeated passes converge to no overlap at all (each pass is one Gauss-Seidel sweep over the pairs).
  for (int pass = 0; pass < 50; ++pass) separate_airframes(p, crowd.data(), crowd.size());
  double closest = 1e9;
  for (std::size_t i = 0; i < crowd.size(); ++i) {
    for (std::size_t j = i + 1; j < crowd.size(); ++j) {
      closest = std::min(closest, (crowd[i].position - crowd[j].position).norm());
    }
  }
  EXPECT_GE(closest, 2 * p.radius - 1e-6);
}

}  // namespace
}  // namespace swarm::world

namespace swarm::world {
namespace {

// Reference for the grid: every initially overlapping pair (i < j, at least one airborne), resolved in
// (i, j) order with the same push as the header documents.
void separate_brute_force(const EyeBotAirframeParams& p, std::vector<AirframeState>& s) {
  const double d0 = 2 * p.radius;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const bool any_airborne = s[i].flight_state != AirframeFlightState::Landed ||
                                s[j].flight_state != AirframeFlightState::Landed;
      if (any_airborne && (s[j].position - s[i].position).squaredNorm() < d0 * d0) pairs.emplace_back(i, j);
    }
  }
  for (const auto& [i, j] : pairs) {
    const Eigen::Vector3d offset = s[j].position - s[i].position;
    const double distance = offset.norm();
    if (distance >= d0) continue;
    const Eigen::Vector3d n = offset / distance;
    s[i].position -= n * ((d0 - distance) * 0.5);
    s[j].position += n * ((d0 - distance) * 0.5);
    const double closing = (s[j].velocity - s[i].velocity).dot(n);
    if (closing < 0) {
      s[i].velocity += n * (closing * 0.5);
      s[j].velocity -= n * (closing * 0.5);
    }
  }
}

TEST(EyeBotAirframe, SeparationGridEqualsBruteForce) {
  const EyeBotAirframeParams p = default_eye_bot_airframe();
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> coordinate(-6.0, 6.0), height(1.0, 2.0), speed(-1.0, 1.0);
  std::vector<AirframeState> grid;
  for (int i = 0; i < 300; ++i) {
    AirframeState s = flying_at(coordinate(rng), coordinate(rng), height(rng));
    s.velocity = {speed(rng), speed(rng), speed(rng)};
    grid.push_back(s);
  }
  std::vector<AirframeState> brute = grid;
  const std::vector<AirframeState> before = grid;
  separate_airframes(p, grid.data(), grid.size());
  separate_brute_force(p, brute);
  int moved = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    EXPECT_EQ(grid[i].position, brute[i].position) << "airframe " << i;
    EXPECT_EQ(grid[i].velocity, brute[i].velocity) << "airframe " << i;
    moved += grid[i].position != before[i].position;
  }
  EXPECT_GT(moved, 50);  // enough overlaps to mean something
}

}  // namespace
}  // namespace swarm::world
