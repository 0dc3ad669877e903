#pragma once
// Eye-bot airframe: a quadrotor-class point mass with first-order attitude (tilt) response, PD position /
// velocity tracking, thrust and tilt limits, and the flight states of the real eye-bot (landed, taking off,
// flying, landing). Simple on purpose: it answers "where is the eye-bot, given its setpoints", not rotor
// aerodynamics.
#include <Eigen/Core>

namespace swarm::world {

struct EyeBotAirframeParams {
  double mass = 2.0;                  // kg (2 kg MTOW class)
  double radius = 0.25;               // m, used for separation
  double gravity = 9.81;              // m/s^2
  double max_thrust = 40.0;           // N (thrust-to-weight ~2)
  double max_tilt = 0.35;             // rad, bounds horizontal acceleration to g tan(max_tilt)
  double attitude_time_constant = 0.15;  // s, first-order tilt response
  double max_horizontal_speed = 1.0;  // m/s
  double max_vertical_speed = 1.0;    // m/s
  double position_gain = 1.2;         // 1/s, position error -> velocity setpoint
  double velocity_gain = 3.0;         // 1/s, velocity error -> acceleration setpoint
  double altitude_gain = 1.5;         // 1/s, altitude error -> climb-rate setpoint
  double climb_gain = 4.0;            // 1/s, climb-rate error -> vertical acceleration
  double takeoff_altitude = 0.05;     // m, above this the airframe counts as airborne
  double landed_altitude = 0.02;      // m, below this while landing it is landed (motors off)
  double landing_speed = 0.3;         // m/s, descent rate in Land mode
  double yaw_gain = 2.0;              // 1/s, yaw error -> yaw rate
  double max_yaw_rate = 1.0;          // rad/s
};

EyeBotAirframeParams default_eye_bot_airframe();

enum class AirframeFlightState { Landed, TakingOff, Flying, Landing };
enum class AirframeMode { Hold, GoTo, Velocity, Land };

struct AirframeSetpoint {
  AirframeMode mode = AirframeMode::Hold;
  Eigen::Vector3d position{0, 0, 0};  // GoTo target; position.z() is also the altitude held in Velocity mode
  Eigen::Vector2d velocity{0, 0};     // Velocity mode, world frame
  double yaw = 0;
};

struct AirframeState {
  Eigen::Vector3d position{0, 0, 0};
  Eigen::Vector3d velocity{0, 0, 0};
  Eigen::Vector2d tilt{0, 0};         // achieved horizontal acceleration direction as (pitch, roll)-like tilt, rad
  double yaw = 0;
  AirframeFlightState flight_state = AirframeFlightState::Landed;
  // Hold mode keeps the position where Hold began.
  Eigen::Vector3d hold_position{0, 0, 0};
  bool holding = false;
};

// Advances one airframe by dt. Landed + a setpoint above takeoff_altitude -> TakingOff -> Flying once within
// 0.1 m of the target altitude; Land -> Landing -> Landed at the floor (z = 0, velocity 0). The floor is at z = 0.
void step_airframe(const EyeBotAirframeParams& params, const AirframeSetpoint& setpoint, double dt,
                   AirframeState& state);

// Keeps airborne eye-bots from flying through each other: pushes apart every pair closer than 2 radius
// (positions and the approaching part of the velocities), in index order so the result is deterministic.
// Uses a uniform grid: O(N k) for N eye-bots with k neighbours each.
void separate_airframes(const EyeBotAirframeParams& params, AirframeState* states, std::size_t count);

}  // namespace swarm::world
