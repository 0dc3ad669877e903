#include "robot_agent/controllers/steering.hpp"

#include <algorithm>
#include <cmath>

namespace swarm::agent {

namespace {
constexpr double kPi = 3.14159265358979323846;
double wrap(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }
}  // namespace

SteeringParams default_steering_params() {
  SteeringParams params;
  params.max_speed = 0.2;
  params.turn_gain = 3.0;
  params.max_turn_rate = 3.0;
  params.max_wheel_speed = 10.0;
  params.half_axle = 0.058;
  params.wheel_radius = 0.032;
  return params;
}

SteeringCommand steer(const Eigen::Vector2d& velocity, double yaw, const SteeringParams& params) {
  SpringDamperParams geometry;
  geometry.half_axle = params.half_axle;
  geometry.wheel_radius = params.wheel_radius;
  geometry.max_wheel_speed = params.max_wheel_speed;

  SteeringCommand command;
  const double wanted = std::min(velocity.norm(), params.max_speed > 0 ? params.max_speed : velocity.norm());
  if (wanted >= kStopSpeed) {
    double error = wrap(std::atan2(velocity.y(), velocity.x()) - yaw);
    double direction = 1;
    if (params.allow_reverse && std::abs(error) > kPi / 2) {
      error = wrap(error - kPi);  // the error of the robot's back
      direction = -1;
    }
    double yaw_rate = params.turn_gain * error;
    if (params.max_turn_rate > 0) yaw_rate = std::clamp(yaw_rate, -params.max_turn_rate, params.max_turn_rate);
    command.velocity = {direction * wanted * std::max(0.0, std::cos(error)), yaw_rate};
  }
  command.velocity = saturate_wheels(geometry, command.velocity);
  command.wheels = wheel_speeds(geometry, command.velocity.speed, command.velocity.yaw_rate);  // eq. (13)
  return command;
}

}  // namespace swarm::agent
