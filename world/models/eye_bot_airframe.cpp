#include "world/models/eye_bot_airframe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

// Response of the defaults, measured by tests/world/test_eye_bot_airframe.cpp (dt = 0.01):
//   - vertical loop: climb-rate setpoint altitude_gain * (z_target - z) clamped to +-max_vertical_speed, then
//     thrust m (g + climb_gain (climb_des - vz)). Linearised: z'' + climb_gain z' + climb_gain altitude_gain z
//     = 0, i.e. s^2 + 4 s + 6: damping ratio 0.82, natural frequency 2.45 rad/s, ~1.2 % overshoot of the
//     linear part (the last 0.67 m, below which the climb rate is no longer saturated).
//     Take-off from the floor to 3.0 m: within 0.05 m of 3.0 m from 3.57 s on; overshoot 0.0099 m.
//   - horizontal loop: velocity setpoint position_gain * error (<= max_horizontal_speed), acceleration setpoint
//     velocity_gain * (v_des - v) (<= g tan(max_tilt)), tilt lagging by attitude_time_constant.
//     Linearised: tau s^3 + s^2 + kv s + kv kp = 0.15 s^3 + s^2 + 3 s + 3.6. A 1 m step settles within
//     0.05 m from 1.63 s on and overshoots by 0.0042 m. Speed is a hard envelope (|v_h| <= 1 m/s).
//   - Land: descends at landing_speed (0.3 m/s), so about 10 s from 3 m, then Landed with motors off.
namespace swarm::world {
namespace {

template <typename Vector>
Vector clamp_norm(const Vector& v, double limit) {
  const double norm = v.norm();
  if (norm > limit && norm > 0) return v * (limit / norm);
  return v;
}

double wrap_angle(double angle) {
  angle = std::remainder(angle, 2 * M_PI);
  return angle <= -M_PI ? angle + 2 * M_PI : angle;
}

bool airborne(AirframeFlightState state) { return state != AirframeFlightState::Landed; }

void come_to_rest_on_floor(AirframeState& state) {
  state.position.z() = 0;
  state.velocity.setZero();
  state.tilt.setZero();
  state.flight_state = AirframeFlightState::Landed;
}

}  // namespace

EyeBotAirframeParams default_eye_bot_airframe() { return EyeBotAirframeParams{}; }

void step_airframe(const EyeBotAirframeParams& params, const AirframeSetpoint& setpoint, double dt,
                   AirframeState& state) {
  if (!(dt > 0)) return;

  // Hold captures the position where it began and keeps it until another mode is commanded; Land reuses the
  // capture to keep its horizontal position while descending.
  const bool captures = setpoint.mode == AirframeMode::Hold || setpoint.mode == AirframeMode::Land;
  if (captures && !state.holding) {
    state.hold_position = state.position;
    state.holding = true;
  } else if (!captures) {
    state.holding = false;
  }

  Eigen::Vector3d target = state.position;
  switch (setpoint.mode) {
    case AirframeMode::Hold:
    case AirframeMode::Land:
      target = state.hold_position;
      break;
    case AirframeMode::GoTo:
    case AirframeMode::Velocity:
      target = setpoint.position;
      break;
  }

  // Flight-state transitions that the setpoint decides.
  switch (state.flight_state) {
    case AirframeFlightState::Landed:
      if (setpoint.mode != AirframeMode::Land && target.z() > params.takeoff_altitude) {
        state.flight_state = AirframeFlightState::TakingOff;
      } else {
        come_to_rest_on_floor(state);  // motors off: nothing moves
        return;
      }
      break;
    case AirframeFlightState::TakingOff:
    case AirframeFlightState::Flying:
      if (setpoint.mode == AirframeMode::Land) state.flight_state = AirframeFlightState::Landing;
      break;
    case AirframeFlightState::Landing:
      if (setpoint.mode != AirframeMode::Land) state.flight_state = AirframeFlightState::Flying;
      break;
  }
  const bool landing = state.flight_state == AirframeFlightState::Landing;

  const double g = params.gravity;
  // Horizontal: velocity setpoint, acceleration setpoint, tilt with a first-order lag, a = g tan(tilt).
  Eigen::Vector2d velocity_setpoint;
  if (setpoint.mode == AirframeMode::Velocity) {
    velocity_setpoint = setpoint.velocity;
  } else {
    velocity_setpoint = params.position_gain * (target.head<2>() - state.position.head<2>());
  }
  velocity_setpoint = clamp_norm(velocity_setpoint, params.max_horizontal_speed);
  const Eigen::Vector2d horizontal_velocity = state.velocity.head<2>();
  const Eigen::Vector2d acceleration_setpoint = clamp_norm(
      Eigen::Vector2d(params.velocity_gain * (velocity_setpoint - horizontal_velocity)),
      g * std::tan(params.max_tilt));
  // Tilt is a vector along the horizontal acceleration, of magnitude atan(|a| / g) <= max_tilt.
  Eigen::Vector2d tilt_setpoint = Eigen::Vector2d::Zero();
  const double acceleration_norm = acceleration_setpoint.norm();
  if (acceleration_norm > 0) {
    tilt_setpoint = acceleration_setpoint * (std::atan(acceleration_norm / g) / acceleration_norm);
  }
  // Still on the floor during take-off: the feet hold it, it cannot tilt into horizontal motion yet.
  const bool on_floor = state.position.z() < params.takeoff_altitude &&
                        state.flight_state == AirframeFlightState::TakingOff;
  if (on_floor) tilt_setpoint.setZero();
  // Exact discretisation of the first-order lag tilt' = (tilt_setpoint - tilt) / attitude_time_constant.
  const double lag = params.attitude_time_constant > 0 ? 1 - std::exp(-dt / params.attitude_time_constant) : 1;
  state.tilt += lag * (tilt_setpoint - state.tilt);
  Eigen::Vector2d horizontal_acceleration = Eigen::Vector2d::Zero();
  const double tilt_norm = state.tilt.norm();
  if (tilt_norm > 0) horizontal_acceleration = state.tilt * (g * std::tan(tilt_norm) / tilt_norm);

  // Vertical: climb-rate setpoint, then thrust m (g + climb_gain (climb_des - vz)) within [0, max_thrust].
  double climb_setpoint = landing ? -params.landing_speed : params.altitude_gain * (target.z() - state.position.z());
  climb_setpoint = std::clamp(climb_setpoint, -params.max_vertical_speed, params.max_vertical_speed);
  const double thrust = std::clamp(params.mass * (g + params.climb_gain * (climb_setpoint - state.velocity.z())),
                                   0.0, params.max_thrust);
  const double vertical_acceleration = thrust / params.mass - g;

  // Semi-implicit Euler; the speed envelope is a hard limit (the drag-limited top speed of the airframe).
  Eigen::Vector2d next_horizontal = clamp_norm(
      Eigen::Vector2d(horizontal_velocity + horizontal_acceleration * dt), params.max_horizontal_speed);
  double next_vertical = std::clamp(state.velocity.z() + vertical_acceleration * dt, -params.max_vertical_speed,
                                    params.max_vertical_speed);
  state.velocity = Eigen::Vector3d(next_horizontal.x(), next_horizontal.y(), next_vertical);
  state.position += state.velocity * dt;

  // The floor.
  if (state.position.z() <= 0) {
    state.position.z() = 0;
    if (state.velocity.z() < 0) state.velocity.z() = 0;
  }

  // Yaw: proportional, rate limited, along the shortest way.
  const double yaw_error = wrap_angle(setpoint.yaw - state.yaw);
  const double yaw_rate = std::clamp(params.yaw_gain * yaw_error, -params.max_yaw_rate, params.max_yaw_rate);
  const double yaw_step = std::abs(yaw_rate * dt) > std::abs(yaw_error) ? yaw_error : yaw_rate * dt;
  state.yaw = wrap_angle(state.yaw + yaw_step);

  // State transitions that the motion decides.
  if (state.flight_state == AirframeFlightState::TakingOff && std::abs(target.z() - state.position.z()) < 0.1) {
    state.flight_state = AirframeFlightState::Flying;
  }
  if (landing && state.position.z() <= params.landed_altitude) come_to_rest_on_floor(state);
}

void separate_airframes(const EyeBotAirframeParams& params, AirframeState* states, std::size_t count) {
  if (count < 2 || !(params.radius > 0)) return;
  const double min_distance = 2 * params.radius;

  // Uniform grid over the horizontal plane, CSR layout, cell size 2 radius: overlapping pairs are in the same
  // or neighbouring cells. Vertical stacking is rare for eye-bots, so a 2D grid keeps k small. A state with a
  // non-finite position is left out (and left alone).
  std::vector<std::int32_t> indexed;
  indexed.reserve(count);
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d& p = states[i].position;
    if (!p.allFinite()) continue;
    if (indexed.empty()) {
      min_x = max_x = p.x();
      min_y = max_y = p.y();
    }
    min_x = std::min(min_x, p.x());
    min_y = std::min(min_y, p.y());
    max_x = std::max(max_x, p.x());
    max_y = std::max(max_y, p.y());
    indexed.push_back(static_cast<std::int32_t>(i));
  }
  if (indexed.size() < 2) return;
  // Bound the number of cells by the robots: a wider spread gets larger cells (still correct, only slower).
  double cell_size = min_distance;
  const double max_cells = 4.0 * static_cast<double>(indexed.size()) + 64;
  while ((std::floor((max_x - min_x) / cell_size) + 1) * (std::floor((max_y - min_y) / cell_size) + 1) >
         max_cells) {
    cell_size *= 2;
  }
  const long width = static_cast<long>(std::floor((max_x - min_x) / cell_size)) + 1;
  const long height = static_cast<long>(std::floor((max_y - min_y) / cell_size)) + 1;
  auto cell_of = [&](const Eigen::Vector3d& p, long& cx, long& cy) {
    cx = std::clamp(static_cast<long>(std::floor((p.x() - min_x) / cell_size)), 0L, width - 1);
    cy = std::clamp(static_cast<long>(std::floor((p.y() - min_y) / cell_size)), 0L, height - 1);
  };
  std::vector<std::int32_t> cell_start(static_cast<std::size_t>(width * height) + 1, 0);
  std::vector<std::int32_t> cell_items(indexed.size());
  std::vector<std::size_t> cell_index(indexed.size());
  for (std::size_t k = 0; k < indexed.size(); ++k) {
    long cx, cy;
    cell_of(states[indexed[k]].position, cx, cy);
    cell_index[k] = static_cast<std::size_t>(cy * width + cx);
    ++cell_start[cell_index[k] + 1];
  }
  for (std::size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
  std::vector<std::int32_t> fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t k = 0; k < indexed.size(); ++k) {
    cell_items[static_cast<std::size_t>(fill[cell_index[k]]++)] = indexed[k];
  }

  // Overlapping pairs (i < j) found at the start of the call, then resolved in (i, j) order.
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  for (const std::int32_t i : indexed) {
    long cx, cy;
    cell_of(states[i].position, cx, cy);
    for (long y = std::max(0L, cy - 1); y <= std::min(height - 1, cy + 1); ++y) {
      for (long x = std::max(0L, cx - 1); x <= std::min(width - 1, cx + 1); ++x) {
        const std::size_t c = static_cast<std::size_t>(y * width + x);
        for (std::int32_t k = cell_start[c]; k < cell_start[c + 1]; ++k) {
          const std::int32_t j = cell_items[static_cast<std::size_t>(k)];
          if (j <= i) continue;
          if (!airborne(states[i].flight_state) && !airborne(states[j].flight_state)) continue;
          if ((states[j].position - states[i].position).squaredNorm() < min_distance * min_distance) {
            pairs.emplace_back(i, j);
          }
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());

  for (const auto& [i, j] : pairs) {
    AirframeState& a = states[i];
    AirframeState& b = states[j];
    Eigen::Vector3d offset = b.position - a.position;
    double distance = offset.norm();
    if (distance >= min_distance) continue;  // already pushed apart by an earlier pair
    // Coincident centres: separate along x, the lower index to the negative side (deterministic).
    const Eigen::Vector3d normal = distance > 1e-12 ? Eigen::Vector3d(offset / distance) : Eigen::Vector3d::UnitX();
    const double overlap = min_distance - distance;
    // A landed eye-bot does not move; the airborne one takes the whole correction.
    const double share_a = !airborne(a.flight_state) ? 0.0 : (!airborne(b.flight_state) ? 1.0 : 0.5);
    const double share_b = 1.0 - share_a;
    a.position -= normal * (overlap * share_a);
    b.position += normal * (overlap * share_b);
    // Remove the approaching part of the relative velocity, shared the same way.
    const double closing = (b.velocity - a.velocity).dot(normal);
    if (closing < 0) {
      a.velocity += normal * (closing * share_a);
      b.velocity -= normal * (closing * share_b);
    }
    for (AirframeState* s : {&a, &b}) {
      if (s->position.z() < 0) {
        s->position.z() = 0;
        if (s->velocity.z() < 0) s->velocity.z() = 0;
      }
    }
  }
}

}  // namespace swarm::world
