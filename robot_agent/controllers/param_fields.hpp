#pragma once
// Registry rows shared by several controllers' parameter tables (param_table.hpp): the spring-damper law's
// parameters (eqs. 13, 14, 19, Table 3.1, and the drive extensions of spring_damper.hpp) and the steering of
// the kinematic behaviours (steering.hpp). `Drive` / `Steering` name the member of the controller's parameter
// struct that holds them.
#include <vector>

#include "robot_agent/controllers/param_table.hpp"
#include "robot_agent/controllers/spring_damper.hpp"
#include "robot_agent/controllers/steering.hpp"

namespace swarm::agent {

// k, c, lambda, [d0,] then the drive extensions and the robot's masses and wheel geometry.
template <class P, SpringDamperParams P::*Drive>
std::vector<ParamField<P>> spring_damper_fields(bool with_d0) {
  std::vector<ParamField<P>> fields = {
      {"k", 0, 1000, "spring stiffness k of eq. (14), N/m (Table 3.1: 7 or 15)",
       [](P& p) -> double& { return (p.*Drive).k; }},
      {"c", 0, 1000, "damping coefficient c of eq. (14), N s/m (Table 3.1: 1 or 1.5)",
       [](P& p) -> double& { return (p.*Drive).c; }},
      {"lambda", 0, 1000, "turning gain lambda of eq. (19), beta' = -lambda F'_x",
       [](P& p) -> double& { return (p.*Drive).lambda; }},
  };
  if (with_d0) {
    fields.push_back(
        {"d0", 0.2, 100, "spring rest length d0 of eq. (14), m", [](P& p) -> double& { return (p.*Drive).d0; }});
  }
  const std::vector<ParamField<P>> rest = {
      {"drag", 0, 100, "extension: viscous drag on v_A in eq. (19), 1/s (0 = the printed law)",
       [](P& p) -> double& { return (p.*Drive).drag; }},
      {"max_speed", 0, 10, "extension: |v_A| limit, m/s (0 = none)",
       [](P& p) -> double& { return (p.*Drive).max_speed; }},
      {"max_turn_rate", 0, 100, "extension: |beta'| limit, rad/s (0 = none)",
       [](P& p) -> double& { return (p.*Drive).max_turn_rate; }},
      {"max_wheel_speed", 0, 1000,
       "extension: wheel speed limit of eq. (13), rad/s, reached by slowing v_A and beta' together (0 = none)",
       [](P& p) -> double& { return (p.*Drive).max_wheel_speed; }},
      {"wheel_mass", 0.001, 100, "m_w of eq. (19), kg (Table 3.1: 0.05)",
       [](P& p) -> double& { return (p.*Drive).wheel_mass; }},
      {"body_mass", 0.001, 1000, "m_r of eq. (19), kg (Table 3.1: 0.4)",
       [](P& p) -> double& { return (p.*Drive).body_mass; }},
      {"half_axle", 0.001, 10, "l of eq. (13), half the wheel track, m (Table 3.1: 0.058)",
       [](P& p) -> double& { return (p.*Drive).half_axle; }},
      {"wheel_radius", 0.001, 10, "r of eq. (13), m (Table 3.1: 0.032)",
       [](P& p) -> double& { return (p.*Drive).wheel_radius; }},
  };
  fields.insert(fields.end(), rest.begin(), rest.end());
  return fields;
}

// max_speed, turn_gain, max_turn_rate, max_wheel_speed, half_axle, wheel_radius.
template <class P, SteeringParams P::*Steering>
std::vector<ParamField<P>> steering_fields() {
  return {
      {"max_speed", 0, 10, "forward speed limit, m/s", [](P& p) -> double& { return (p.*Steering).max_speed; }},
      {"turn_gain", 0, 100, "yaw rate per radian of heading error, 1/s",
       [](P& p) -> double& { return (p.*Steering).turn_gain; }},
      {"max_turn_rate", 0, 100, "|yaw rate| limit, rad/s (0 = none)",
       [](P& p) -> double& { return (p.*Steering).max_turn_rate; }},
      {"max_wheel_speed", 0, 1000, "wheel speed limit of eq. (13), rad/s (0 = none)",
       [](P& p) -> double& { return (p.*Steering).max_wheel_speed; }},
      {"half_axle", 0.001, 10, "l of eq. (13), half the wheel track, m",
       [](P& p) -> double& { return (p.*Steering).half_axle; }},
      {"wheel_radius", 0.001, 10, "r of eq. (13), m", [](P& p) -> double& { return (p.*Steering).wheel_radius; }},
  };
}

// Appends `more` to `fields`.
template <class P>
std::vector<ParamField<P>> concat(std::vector<ParamField<P>> fields, const std::vector<ParamField<P>>& more) {
  fields.insert(fields.end(), more.begin(), more.end());
  return fields;
}

}  // namespace swarm::agent
