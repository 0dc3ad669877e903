#pragma once
// Foot-bot wheel dynamics: the thesis' Maggi equations (10)-(12) with the Table 3.1 parameters.
//   M q'' + F(q') = U,   q' = [alpha_1', alpha_2'] wheel angular speeds, U = [M_1, M_2] wheel torques
// The commanded wheel speeds (eq. 13) are reached through these dynamics by a torque-limited motor speed
// loop, not set instantly. Eq. (9) as printed has `I_zr alpha''` where a_3 = I_zw is meant (eq. 12).
namespace swarm::world {

struct FootBotDriveParams {
  double wheel_mass = 0.05;         // m_w, kg
  double chassis_mass = 0.4;        // m_r, kg
  double chassis_inertia_z = 0.08;  // I_zr, kg m^2
  double wheel_inertia_x = 0.01;    // I_xw, kg m^2
  double wheel_inertia_z = 0.03;    // I_zw, kg m^2
  double wheel_load = 22.0;         // N_1 = N_2, N
  double half_axle = 0.058;         // l, m
  double wheel_radius = 0.032;      // r, m
  double rolling_friction = 0.004;  // f_1 = f_2, m
  double max_torque = 1.0;          // |M_i| limit of the motors, N m
  double motor_gain = 2.0;          // speed loop proportional gain, N m per rad/s of error
  double max_wheel_speed = 10.0;    // rad/s, commands are clamped to +-this (0.32 m/s at r = 0.032)
};

FootBotDriveParams default_foot_bot_drive();

// a_1 .. a_5 of eq. (12).
struct DriveCoefficients {
  double a1, a2, a3, a4, a5;
};
DriveCoefficients drive_coefficients(const FootBotDriveParams& params);

struct WheelSpeeds {
  double left = 0;   // alpha_2', rad/s
  double right = 0;  // alpha_1', rad/s
};

// Integrates eq. (10) over dt (semi-implicit Euler, with the sgn() friction handled as Coulomb friction:
// a wheel at rest stays at rest while |net torque| <= a_4), motor torque
// U = clamp(motor_gain * (commanded - current), +-max_torque). Commands are clamped to +-max_wheel_speed.
WheelSpeeds step_wheels(const FootBotDriveParams& params, const WheelSpeeds& current,
                        const WheelSpeeds& commanded, double dt);

// Eq. (5): chassis forward speed v_A = r/2 (alpha_1' + alpha_2') and yaw rate beta' = r/(2l) (alpha_1' - alpha_2').
// Wheel 1 is the right wheel: eq. (5) turns the robot counter-clockwise for alpha_1' > alpha_2', which is
// what a faster right wheel does (the eqs. (10)-(12) dynamics are symmetric in the two wheels).
struct ChassisVelocity {
  double forward = 0;   // m/s
  double yaw_rate = 0;  // rad/s
};
ChassisVelocity chassis_velocity(const FootBotDriveParams& params, const WheelSpeeds& wheels);

}  // namespace swarm::world
