#pragma once
// The virtual spring-damper mesh of the thesis (sect. 3.7-3.8): link force, force sum, rotation into the robot
// frame, speed integration and wheel speeds, as small pure functions; SpringDamperDrive keeps the one piece of
// state the law has (the integrated speed v_A of eq. 19).
//
// Conventions. World frame: x, y, angles counter-clockwise from +x. The robot's heading is beta (its yaw).
// Robot frame as in the thesis: F'_y along the heading (the direction of V_A), F'_x to the robot's right.
//
// Extensions that are not in the thesis (each has a parameter; its value 0 gives back the pure thesis law):
//   drag            viscous drag on the robot's own speed in eq. (19), see integrate_speed();
//   max_speed       |v_A| limit (a real foot-bot tops out near 0.3 m/s);
//   max_turn_rate   |beta'| limit;
//   max_wheel_speed wheel speed limit of eq. (13), applied by scaling v_A and beta' together.
#include <Eigen/Core>

#include <vector>

namespace swarm::agent {

struct SpringDamperParams {
  double k = 0;            // N/m, spring stiffness (eq. 14)
  double c = 0;            // N s/m, damping coefficient (eq. 14)
  double lambda = 0;       // rad/(s N), turning gain (eq. 19)
  double d0 = 0;           // m, spring rest length (eq. 14)
  double wheel_mass = 0;   // m_w, kg (eq. 19)
  double body_mass = 0;    // m_r, kg (eq. 19)
  double half_axle = 0;    // l, m, half the distance between the wheel centres (eq. 13)
  double wheel_radius = 0; // r, m (eq. 13)
  // Extensions (0 = off, the pure thesis law).
  double drag = 0;             // 1/s, v_A' = F'_y / (2 m_w + m_r) - drag v_A
  double max_speed = 0;        // m/s, |v_A| limit
  double max_turn_rate = 0;    // rad/s, |beta'| limit
  double max_wheel_speed = 0;  // rad/s, |alpha_i'| limit
};

// Table 3.1, parameter set 1 (k 7, c 1), with the extension defaults the line formation was tuned with.
SpringDamperParams default_spring_damper_params();
// Table 3.1, parameter set 2 (k 15, c 1.5); everything else as set 1.
SpringDamperParams table_3_1_set_2_params();

// 2 m_w + m_r, the mass that the forward force accelerates (eq. 19).
double drive_mass(const SpringDamperParams& params);

// eq. (14): F_ij = k (d_ij - d0) + c d/dt(d_ij - d0). d0 is constant, so d/dt(d_ij - d0) = d/dt d_ij.
// Positive = stretched: the link pulls robot i toward robot j.
double link_force(const SpringDamperParams& params, double distance, double distance_rate);

// One link as eq. (17) sums it: its force F_ij and the world-frame direction alpha_ij from robot i to robot j.
struct LinkForce {
  double force = 0;      // N, eq. (14)
  double direction = 0;  // rad, alpha_ij
};

// eq. (17): F_x = sum F_ij cos(alpha_ij), F_y = sum F_ij sin(alpha_ij) (the world-frame total of eq. 16).
Eigen::Vector2d world_force(const std::vector<LinkForce>& links);

// The total force in the robot frame.
struct RobotFrameForce {
  double right = 0;    // F'_x, N, towards the robot's right
  double forward = 0;  // F'_y, N, along the heading
};

// eq. (18), rotate into the robot frame by phi = beta - pi/2.
RobotFrameForce to_robot_frame(const Eigen::Vector2d& force, double beta);

// eq. (19), one explicit Euler step of v_A = integral F'_y / (2 m_w + m_r) dt, plus the drag extension,
// then |v_A| <= max_speed.
double integrate_speed(const SpringDamperParams& params, double speed, double forward_force, double dt);

// eq. (19): beta' = -lambda F'_x, then |beta'| <= max_turn_rate.
double turn_rate(const SpringDamperParams& params, double right_force);

// Wheel 1 is the right wheel: eq. (5) turns the robot counter-clockwise for alpha_1' > alpha_2', which is what
// a faster right wheel does (the world's drive model and the hardware bridges use the same convention).
struct WheelSpeeds {
  double left = 0;   // alpha_2', rad/s
  double right = 0;  // alpha_1', rad/s
};

// eq. (13): alpha_1' = v_A / r + beta' l / r (right), alpha_2' = v_A / r - beta' l / r (left). No limit applied.
WheelSpeeds wheel_speeds(const SpringDamperParams& params, double speed, double yaw_rate);

struct BodyVelocity {
  double speed = 0;      // v_A, m/s
  double yaw_rate = 0;   // beta', rad/s
};

// Scales v_A and beta' by one common factor so that neither wheel of eq. (13) exceeds max_wheel_speed: the
// robot keeps the curvature it was asked for and only slows down.
BodyVelocity saturate_wheels(const SpringDamperParams& params, const BodyVelocity& velocity);

// What one step of the law produced, for the actuators and for tests and logs.
struct DriveCommand {
  RobotFrameForce force;   // eq. (18)
  BodyVelocity velocity;   // eq. (19) after the limits
  WheelSpeeds wheels;      // eq. (13)
};

// eqs. (18), (19), (13) chained, with the one state the law has: the integrated speed v_A.
class SpringDamperDrive {
 public:
  explicit SpringDamperDrive(const SpringDamperParams& params) : params_(params) {}

  // world_force: eq. (16)-(17) total plus any extra force, world frame; beta: own yaw; dt: time since last step.
  DriveCommand step(const Eigen::Vector2d& world_force, double beta, double dt);

  double speed() const { return speed_; }
  void reset() { speed_ = 0; }
  const SpringDamperParams& params() const { return params_; }

 private:
  SpringDamperParams params_;
  double speed_ = 0;  // v_A, the speed actually commanded last step (after the wheel limit: no wind-up)
};

}  // namespace swarm::agent
