#include "robot_agent/controllers/spring_damper.hpp"

#include <algorithm>
#include <cmath>

namespace swarm::agent {

namespace {

constexpr double kHalfPi = 1.57079632679489661923;

// Symmetric clamp; a limit of 0 means "no limit" (the pure thesis law).
double limit(double value, double max_abs) {
  if (max_abs <= 0) return value;
  return std::clamp(value, -max_abs, max_abs);
}

}  // namespace

SpringDamperParams default_spring_damper_params() {
  SpringDamperParams params;
  // Table 3.1, set 1.
  params.k = 7.0;
  params.c = 1.0;
  params.lambda = 4.0;
  params.d0 = 1.0;
  params.wheel_mass = 0.05;
  params.body_mass = 0.4;
  params.half_axle = 0.058;
  params.wheel_radius = 0.032;
  // Extensions. Eq. (19) integrates F'_y with nothing that slows the robot down but the link dampers, and those
  // act only along the links: motion across a link (the bending mode of a chain) and a drift of the whole swarm
  // are undamped, so a chain swings and drifts for ever. A viscous drag on v_A settles it. 4 /s (time constant
  // 0.25 s, 2.5 ticks) was the most robust value in the closed-loop sweeps (exact readings, 2 cm range noise,
  // 20% packet loss; both Table 3.1 sets): 1-3 /s let range noise shake set 2 out of tolerance, 6 /s is slower.
  // 0 is the printed law.
  params.drag = 4.0;
  params.max_speed = 0.3;        // m/s, a foot-bot's top speed is ~0.3 m/s (10 rad/s at r = 0.032 m)
  params.max_turn_rate = 3.0;    // rad/s, about what the wheel limit allows when turning on the spot
  params.max_wheel_speed = 10.0; // rad/s, the foot-bot's wheel limit
  return params;
}

SpringDamperParams table_3_1_set_2_params() {
  SpringDamperParams params = default_spring_damper_params();
  params.k = 15.0;
  params.c = 1.5;
  return params;
}

double drive_mass(const SpringDamperParams& params) { return 2 * params.wheel_mass + params.body_mass; }

double link_force(const SpringDamperParams& params, double distance, double distance_rate) {
  // eq. (14): spring plus damper in parallel.
  return params.k * (distance - params.d0) + params.c * distance_rate;
}

Eigen::Vector2d world_force(const std::vector<LinkForce>& links) {
  // eq. (16)-(17): the sum of the link force vectors.
  Eigen::Vector2d total(0, 0);
  for (const LinkForce& link : links) {
    total.x() += link.force * std::cos(link.direction);
    total.y() += link.force * std::sin(link.direction);
  }
  return total;
}

RobotFrameForce to_robot_frame(const Eigen::Vector2d& force, double beta) {
  // eq. (18), rotate into the robot frame by phi = beta - pi/2. The thesis prints
  //   F'_x = -F_x sin(phi) + F_y cos(phi),  F'_y = F_x cos(phi) + F_y sin(phi),
  // but as printed the first line is the component along the heading (phi = beta - pi/2 gives
  // -sin(phi) = cos(beta), cos(phi) = sin(beta)) and the second the one to the right; the text says the -pi/2
  // "brings F_y in the direction of V_a", and eq. (19) drives v_A with F'_y. So the two left-hand labels are
  // swapped in print; we implement the text: F'_y forward, F'_x rightward.
  const double phi = beta - kHalfPi;
  RobotFrameForce out;
  out.forward = -force.x() * std::sin(phi) + force.y() * std::cos(phi);
  out.right = force.x() * std::cos(phi) + force.y() * std::sin(phi);
  return out;
}

double integrate_speed(const SpringDamperParams& params, double speed, double forward_force, double dt) {
  // eq. (19), explicit Euler: v_A += dt F'_y / (2 m_w + m_r); the drag extension adds -drag v_A.
  const double acceleration = forward_force / drive_mass(params) - params.drag * speed;
  return limit(speed + dt * acceleration, params.max_speed);
}

double turn_rate(const SpringDamperParams& params, double right_force) {
  // eq. (19): a force to the right (F'_x > 0) turns the robot clockwise, towards it.
  return limit(-params.lambda * right_force, params.max_turn_rate);
}

WheelSpeeds wheel_speeds(const SpringDamperParams& params, double speed, double yaw_rate) {
  // eq. (13).
  const double r = params.wheel_radius;
  const double l = params.half_axle;
  const double alpha1 = speed / r + yaw_rate * l / r;  // right wheel
  const double alpha2 = speed / r - yaw_rate * l / r;  // left wheel
  return {alpha2, alpha1};
}

BodyVelocity saturate_wheels(const SpringDamperParams& params, const BodyVelocity& velocity) {
  if (params.max_wheel_speed <= 0) return velocity;
  const WheelSpeeds wheels = wheel_speeds(params, velocity.speed, velocity.yaw_rate);
  const double largest = std::max(std::abs(wheels.left), std::abs(wheels.right));
  if (largest <= params.max_wheel_speed) return velocity;
  const double scale = params.max_wheel_speed / largest;
  return {velocity.speed * scale, velocity.yaw_rate * scale};
}

DriveCommand SpringDamperDrive::step(const Eigen::Vector2d& world_force, double beta, double dt) {
  DriveCommand command;
  command.force = to_robot_frame(world_force, beta);  // eq. (18)
  const BodyVelocity wanted{integrate_speed(params_, speed_, command.force.forward, dt),  // eq. (19)
                            turn_rate(params_, command.force.right)};
  command.velocity = saturate_wheels(params_, wanted);
  command.wheels = wheel_speeds(params_, command.velocity.speed, command.velocity.yaw_rate);  // eq. (13)
  speed_ = command.velocity.speed;
  return command;
}

}  // namespace swarm::agent
