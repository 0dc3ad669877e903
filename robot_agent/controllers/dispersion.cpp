#include "robot_agent/controllers/dispersion.hpp"

#include <algorithm>
#include <cmath>

#include "robot_agent/controllers/param_fields.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

constexpr const char* kName = "dispersion";

const std::vector<ParamField<DispersionParams>>& table() {
  using P = DispersionParams;
  static const std::vector<ParamField<P>> fields = concat(
      steering_fields<P, &P::steering>(),
      {
          {"distance", 0.2, 100,
           "a robot moves away from every foot-bot closer than this and stops when none is, m (at most the "
           "range-and-bearing range)",
           [](P& p) -> double& { return p.distance; }},
          {"gain", 0, 100, "wanted velocity per metre of intrusion, 1/s", [](P& p) -> double& { return p.gain; }},
          {"min_speed", 0, 10, "speed while any foot-bot is too close, at least, m/s",
           [](P& p) -> double& { return p.min_speed; }},
          {"k_avoid", 0, 10, "push away from proximity readings (walls), m/s per unit reading",
           [](P& p) -> double& { return p.k_avoid; }},
          {"neighbour_timeout", 0, 10, "a foot-bot whose packets stop is kept where it was last heard for this long, s",
           [](P& p) -> double& { return p.neighbour_timeout; }},
      });
  return fields;
}

}  // namespace

DispersionParams default_dispersion_params() {
  DispersionParams params;
  params.steering = default_steering_params();
  params.steering.max_speed = 0.15;
  params.steering.allow_reverse = true;
  params.distance = 1.0;
  params.gain = 0.5;
  params.min_speed = 0.05;
  params.k_avoid = 0.2;
  params.neighbour_timeout = 0.5;
  return params;
}

std::vector<ParamInfo> dispersion_param_infos() { return param_infos(table(), default_dispersion_params()); }

DispersionParams dispersion_params(const std::map<std::string, double>& values) {
  DispersionParams params = fill_params(table(), default_dispersion_params(), values);
  params.steering.allow_reverse = true;
  return params;
}

DispersionController::DispersionController(const DispersionParams& params, const ControllerContext& context)
    : params_(params),
      index_(rab::robot_index(context.robot_id)),
      clock_(context.tick_period),
      table_({params.neighbour_timeout, 0, false}, index_) {
  if (!(context.tick_period > 0)) {
    throw ParameterError(std::string("controller '") + kName + "': tick period must be positive");
  }
}

FootBotActions DispersionController::step(const FootBotReadings& readings) {
  const StepClock::Step step = clock_.advance(readings.time);
  const std::vector<Neighbour>& known = table_.update(readings.rab, readings.pose, step);
  const Eigen::Vector2d own(readings.pose.x, readings.pose.y);

  status_ = DispersionStatus{};
  Eigen::Vector2d wanted(0, 0);
  for (const Neighbour& neighbour : known) {
    if (neighbour.distance >= params_.distance) continue;
    ++status_.too_close;
    Eigen::Vector2d away = own - neighbour.position;
    // On top of each other: away along the bearing's opposite.
    if (away.norm() < 1e-9) away = -Eigen::Vector2d(std::cos(neighbour.direction), std::sin(neighbour.direction));
    wanted += params_.gain * (params_.distance - neighbour.distance) * away.normalized();
  }
  if (status_.too_close > 0 && wanted.norm() < params_.min_speed) {
    // Pushed equally from opposite sides: any way out is better than none, so keep the direction if there is
    // one, else go along the heading.
    wanted = wanted.norm() > 1e-9 ? Eigen::Vector2d(wanted.normalized() * params_.min_speed)
                                  : Eigen::Vector2d(params_.min_speed * std::cos(readings.pose.yaw),
                                                    params_.min_speed * std::sin(readings.pose.yaw));
  }
  if (status_.too_close > 0) wanted += proximity_repulsion(readings, params_.k_avoid);
  status_.wanted = wanted;
  status_.command = steer(wanted, readings.pose.yaw, params_.steering);

  FootBotActions actions;
  actions.left_wheel_speed = status_.command.wheels.left;
  actions.right_wheel_speed = status_.command.wheels.right;
  actions.rab_data = rab::encode(rab::kFootBot, index_);
  const double v = status_.command.velocity.speed;
  const double yaw = readings.pose.yaw;
  rab::encode_motion(actions.rab_data, {yaw, v * std::cos(yaw), v * std::sin(yaw), status_.too_close});
  // green: nobody within `distance`; yellow: moving away.
  actions.leds.fill(status_.too_close == 0 ? Rgb{0, 255, 0} : Rgb{255, 255, 0});
  return actions;
}

std::unique_ptr<FootBotController> make_dispersion(const std::map<std::string, double>& values,
                                                   const ControllerContext& context) {
  return std::make_unique<DispersionController>(dispersion_params(values), context);
}

}  // namespace swarm::agent
