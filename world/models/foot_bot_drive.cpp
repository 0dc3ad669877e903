#include "world/models/foot_bot_drive.hpp"

#include <algorithm>
#include <array>
#include <cmath>

// Response of the defaults (Table 3.1, max_torque 1 N m, motor_gain 2 N m s/rad), measured by
// tests/world/test_foot_bot_drive.cpp with dt = 0.01:
//   - the two modes of eq. (11) have inertias J_forward = M11 + M12 = 2 a1 + a3 = 0.030256 kg m^2 (equal
//     wheel speeds) and J_turn = M11 - M12 = 2 a2 + a3 = 0.085358 kg m^2 (opposite wheel speeds);
//   - a step command saturates the motors while motor_gain * error > max_torque, i.e. while the error is
//     above 0.5 rad/s, accelerating at (max_torque - a4) / J: 30.1 rad/s^2 forward, 10.7 rad/s^2 turning;
//   - below that the P loop is linear with time constant J / motor_gain: 0.0151 s forward, 0.0427 s turning;
//   - from rest to 95 % of a (5, 5) rad/s command takes 0.16 s; to 95 % of (5, -5) rad/s takes 0.46 s;
//   - steady state: the P loop settles where motor_gain * error = a4, i.e. a4 / motor_gain = 0.044 rad/s
//     below the command (0.9 % of 5 rad/s, 1.4 mm/s at the rim). A command with motor_gain * |command| <= a4
//     (|command| <= 0.044 rad/s) leaves a wheel at rest: the motor cannot beat rolling friction. The loop is
//     kept stateless (no integral term) so that step_wheels stays a pure function of (speeds, command).
namespace swarm::world {
namespace {

double clamp_abs(double value, double limit) { return std::clamp(value, -limit, limit); }

double sign(double value) { return value > 0 ? 1.0 : (value < 0 ? -1.0 : 0.0); }

// Eq. (11): M = [[a1 + a2 + a3, a1 - a2], [a1 - a2, a1 + a2 + a3]].
struct InertiaMatrix {
  double diagonal;
  double off_diagonal;
  double determinant() const { return diagonal * diagonal - off_diagonal * off_diagonal; }
};

InertiaMatrix inertia_matrix(const DriveCoefficients& a) {
  return {a.a1 + a.a2 + a.a3, a.a1 - a.a2};
}

// Wheel accelerations of eq. (10), M q'' = U - F, with Coulomb friction of magnitude limit[i] per wheel.
// A moving wheel feels -limit sgn(speed). A wheel at rest either sticks (q''_i = 0, with the friction torque
// whatever keeps it there, if that is within +-limit) or starts to slide (friction +-limit opposing the
// acceleration). M is symmetric positive definite, so exactly one stick/slide combination is consistent
// (a 2-wheel linear complementarity problem); the combinations are tried sticking-first.
std::array<double, 2> wheel_accelerations(const InertiaMatrix& m, const std::array<double, 2>& speed,
                                          const std::array<double, 2>& torque,
                                          const std::array<double, 2>& limit) {
  // mode: 0 = stick, +1 / -1 = slide with the acceleration of that sign (friction -+limit).
  constexpr int kStick = 0;
  const double det = m.determinant();
  auto solve_free = [&](const std::array<double, 2>& friction) {
    // 2x2 inverse in closed form: M^-1 = 1/det [[d, -o], [-o, d]].
    const double r0 = torque[0] - friction[0], r1 = torque[1] - friction[1];
    return std::array<double, 2>{(m.diagonal * r0 - m.off_diagonal * r1) / det,
                                 (m.diagonal * r1 - m.off_diagonal * r0) / det};
  };

  std::array<std::array<int, 2>, 9> candidates{};
  std::size_t candidate_count = 0;
  std::array<std::array<int, 3>, 2> options{};
  std::array<std::size_t, 2> option_count{};
  for (int i = 0; i < 2; ++i) {
    if (speed[i] != 0.0) {
      options[i] = {static_cast<int>(sign(speed[i])), 0, 0};  // moving: direction fixed by the speed
      option_count[i] = 1;
    } else {
      options[i] = {kStick, +1, -1};
      option_count[i] = 3;
    }
  }
  for (std::size_t i = 0; i < option_count[0]; ++i) {
    for (std::size_t j = 0; j < option_count[1]; ++j) {
      candidates[candidate_count++] = {options[0][i], options[1][j]};
    }
  }
  // Prefer combinations with more sticking wheels (then the order above).
  std::stable_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(candidate_count),
                   [](const std::array<int, 2>& x, const std::array<int, 2>& y) {
                     return (x[0] == 0) + (x[1] == 0) > (y[0] == 0) + (y[1] == 0);
                   });

  for (std::size_t c = 0; c < candidate_count; ++c) {
    const auto& mode = candidates[c];
    std::array<double, 2> accel{0, 0};
    std::array<double, 2> friction{0, 0};
    if (mode[0] == kStick && mode[1] == kStick) {
      friction = torque;  // both at rest: friction balances the motors
    } else if (mode[0] == kStick || mode[1] == kStick) {
      const int stuck = mode[0] == kStick ? 0 : 1;
      const int free = 1 - stuck;
      friction[free] = limit[free] * mode[free];
      accel[free] = (torque[free] - friction[free]) / m.diagonal;
      friction[stuck] = torque[stuck] - m.off_diagonal * accel[free];
    } else {
      friction = {limit[0] * mode[0], limit[1] * mode[1]};
      accel = solve_free(friction);
    }
    bool consistent = true;
    for (int i = 0; i < 2; ++i) {
      if (mode[i] == kStick) {
        consistent = consistent && std::abs(friction[i]) <= limit[i];
      } else if (speed[i] == 0.0) {
        consistent = consistent && accel[i] * mode[i] > 0;  // a wheel breaking away moves the way it slides
      }
    }
    if (consistent) return accel;
  }
  // Unreachable for a positive definite M; fall back to friction opposing the motors.
  return solve_free({limit[0] * sign(torque[0]), limit[1] * sign(torque[1])});
}

}  // namespace

FootBotDriveParams default_foot_bot_drive() { return FootBotDriveParams{}; }

DriveCoefficients drive_coefficients(const FootBotDriveParams& p) {
  // eq. (12)
  DriveCoefficients a{};
  a.a1 = (2 * p.wheel_mass + p.chassis_mass) * (p.wheel_radius / 2) * (p.wheel_radius / 2);
  a.a2 = (2 * p.wheel_mass * p.half_axle * p.half_axle + 2 * p.wheel_inertia_x + p.chassis_inertia_z) *
         p.wheel_radius / (2 * p.half_axle);
  a.a3 = p.wheel_inertia_z;
  a.a4 = p.wheel_load * p.rolling_friction;
  a.a5 = p.wheel_load * p.rolling_friction;
  return a;
}

WheelSpeeds step_wheels(const FootBotDriveParams& params, const WheelSpeeds& current,
                        const WheelSpeeds& commanded, double dt) {
  if (!(dt > 0)) return current;
  const DriveCoefficients a = drive_coefficients(params);
  const InertiaMatrix m = inertia_matrix(a);
  const std::array<double, 2> command{clamp_abs(commanded.left, params.max_wheel_speed),
                                      clamp_abs(commanded.right, params.max_wheel_speed)};
  const std::array<double, 2> friction_limit{a.a4, a.a5};

  // Explicit Euler is stable for the linear part of the loop if dt * motor_gain / J_min < 2; sub-step so
  // that it stays <= 0.25 (no overshoot, error shrinks by >= 25 % per sub-step) whatever dt the caller uses.
  // The smallest eigenvalue of M is min(M11 + M12, M11 - M12) = min(2 a1 + a3, 2 a2 + a3).
  const double smallest_inertia = std::min(m.diagonal + m.off_diagonal, m.diagonal - m.off_diagonal);
  int substeps = 1;
  if (params.motor_gain > 0 && smallest_inertia > 0) {
    const double max_substep = 0.25 * smallest_inertia / params.motor_gain;
    substeps = std::max(1, static_cast<int>(std::ceil(dt / max_substep - 1e-9)));
  }
  const double h = dt / substeps;

  std::array<double, 2> speed{current.left, current.right};
  for (int s = 0; s < substeps; ++s) {
    // Motor speed loop: U = clamp(motor_gain * (command - speed), +-max_torque).
    const std::array<double, 2> torque{
        clamp_abs(params.motor_gain * (command[0] - speed[0]), params.max_torque),
        clamp_abs(params.motor_gain * (command[1] - speed[1]), params.max_torque)};
    const std::array<double, 2> accel = wheel_accelerations(m, speed, torque, friction_limit);
    for (int i = 0; i < 2; ++i) {
      const double next = speed[i] + accel[i] * h;
      // A moving wheel whose speed would reach or cross zero stops at zero for this sub-step instead of
      // reversing: sgn() friction would otherwise make it chatter around 0. The next sub-step decides, from
      // rest, whether the motor breaks it away the other way.
      if (speed[i] != 0.0 && next * speed[i] <= 0.0) {
        speed[i] = 0.0;
      } else {
        speed[i] = next;
      }
    }
  }
  return {speed[0], speed[1]};
}

ChassisVelocity chassis_velocity(const FootBotDriveParams& params, const WheelSpeeds& wheels) {
  // eq. (5)
  ChassisVelocity v;
  v.forward = params.wheel_radius / 2 * (wheels.left + wheels.right);
  v.yaw_rate = params.wheel_radius / (2 * params.half_axle) * (wheels.right - wheels.left);  // alpha_1' = right
  return v;
}

}  // namespace swarm::world
