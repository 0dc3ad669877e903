#pragma once
// Driving a foot-bot along a wanted world-frame velocity, for the kinematic behaviours (aggregation, dispersion,
// flocking, the leader's path): turn toward the wanted direction at a rate proportional to the heading error,
// and go forward at the wanted speed times the cosine of that error (nothing while it points more than 90
// degrees away, unless reversing is allowed, when the robot drives backwards along it instead). The wheel speeds
// come from eq. (13), slowed together to the wheel limit as the spring-damper drive does.
#include <Eigen/Core>

#include "robot_agent/controllers/spring_damper.hpp"

namespace swarm::agent {

struct SteeringParams {
  double max_speed = 0;        // m/s, |forward speed| limit
  double turn_gain = 0;        // 1/s, yaw rate per rad of heading error
  double max_turn_rate = 0;    // rad/s
  double max_wheel_speed = 0;  // rad/s (0 = none)
  double half_axle = 0;        // l of eq. (13), m
  double wheel_radius = 0;     // r of eq. (13), m
  bool allow_reverse = false;  // drive backwards when the wanted direction is behind
};

// max_speed 0.2 m/s, turn_gain 3 /s, max_turn_rate 3 rad/s, the foot-bot's wheels (Table 3.1 geometry, 10 rad/s).
SteeringParams default_steering_params();

// Wanted speeds below this (m/s) mean "stop": no turning on the spot toward a vanishing velocity.
constexpr double kStopSpeed = 1e-3;

struct SteeringCommand {
  BodyVelocity velocity;  // v_A and beta', after the limits
  WheelSpeeds wheels;     // eq. (13)
};

SteeringCommand steer(const Eigen::Vector2d& velocity, double yaw, const SteeringParams& params);

}  // namespace swarm::agent
