#include "robot_agent/controllers/flocking.hpp"

#include <algorithm>
#include <cmath>

#include "robot_agent/controllers/param_fields.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

constexpr const char* kName = "flocking";

const std::vector<ParamField<FlockingParams>>& table() {
  using P = FlockingParams;
  static const std::vector<ParamField<P>> fields = [] {
    std::vector<ParamField<P>> steering = steering_fields<P, &P::steering>();
    // The steering's speed limit is the flock's cruise speed: name it so.
    steering.front() = {"cruise_speed", 0, 10, "forward speed when heading where it wants, m/s",
                        [](P& p) -> double& { return p.steering.max_speed; }};
    return concat(steering,
                  {
                      {"flock_range", 0.1, 100, "foot-bots heard within this are flockmates, m",
                       [](P& p) -> double& { return p.flock_range; }},
                      {"separation", 0, 100, "flockmates closer than this push the robot away, m",
                       [](P& p) -> double& { return p.separation; }},
                      {"w_alignment", 0, 100, "weight of the mean heading of the flockmates",
                       [](P& p) -> double& { return p.w_alignment; }},
                      {"w_cohesion", 0, 100, "weight of the pull toward the flockmates' centroid",
                       [](P& p) -> double& { return p.w_cohesion; }},
                      {"w_separation", 0, 100, "weight of the push away from flockmates within separation",
                       [](P& p) -> double& { return p.w_separation; }},
                      {"goal_x", -1e4, 1e4, "common goal direction, x, world frame ((0, 0) = none)",
                       [](P& p) -> double& { return p.goal_x; }},
                      {"goal_y", -1e4, 1e4, "common goal direction, y, world frame ((0, 0) = none)",
                       [](P& p) -> double& { return p.goal_y; }},
                      {"w_goal", 0, 100, "weight of the goal direction", [](P& p) -> double& { return p.w_goal; }},
                      {"k_avoid", 0, 1000, "weight of the push away from proximity readings, per unit reading",
                       [](P& p) -> double& { return p.k_avoid; }},
                      {"neighbour_timeout", 0, 10,
                       "a foot-bot whose packets stop is kept (moved on with the velocity it told) for this long, s",
                       [](P& p) -> double& { return p.neighbour_timeout; }},
                  });
  }();
  return fields;
}

}  // namespace

FlockingParams default_flocking_params() {
  FlockingParams params;
  params.steering = default_steering_params();
  params.steering.max_speed = 0.1;
  params.steering.turn_gain = 2.0;
  params.flock_range = 2.0;
  params.separation = 0.6;
  params.w_alignment = 1.0;
  params.w_cohesion = 0.5;
  params.w_separation = 2.0;
  params.goal_x = 0;
  params.goal_y = 0;
  params.w_goal = 0.5;
  params.k_avoid = 2.0;
  params.neighbour_timeout = 0.5;
  return params;
}

std::vector<ParamInfo> flocking_param_infos() { return param_infos(table(), default_flocking_params()); }

FlockingParams flocking_params(const std::map<std::string, double>& values) {
  return fill_params(table(), default_flocking_params(), values);
}

FlockingController::FlockingController(const FlockingParams& params, const ControllerContext& context)
    : params_(params),
      index_(rab::robot_index(context.robot_id)),
      clock_(context.tick_period),
      table_({params.neighbour_timeout, 0, true}, index_) {
  if (!(context.tick_period > 0)) {
    throw ParameterError(std::string("controller '") + kName + "': tick period must be positive");
  }
}

FootBotActions FlockingController::step(const FootBotReadings& readings) {
  const StepClock::Step step = clock_.advance(readings.time);
  const std::vector<Neighbour>& known = table_.update(readings.rab, readings.pose, step);
  const Eigen::Vector2d own(readings.pose.x, readings.pose.y);
  const double yaw = readings.pose.yaw;
  const Eigen::Vector2d heading(std::cos(yaw), std::sin(yaw));

  status_ = FlockingStatus{};
  Eigen::Vector2d headings(0, 0), centroid(0, 0);
  int told = 0;
  for (const Neighbour& neighbour : known) {
    if (neighbour.distance > params_.flock_range) continue;
    ++status_.flockmates;
    centroid += neighbour.position;
    if (neighbour.motion) {
      headings += Eigen::Vector2d(std::cos(neighbour.motion->heading), std::sin(neighbour.motion->heading));
      ++told;
    }
    if (neighbour.distance < params_.separation) {
      const Eigen::Vector2d away = own - neighbour.position;
      if (away.norm() > 1e-9) {
        status_.separation += (params_.separation - neighbour.distance) / params_.separation * away.normalized();
      }
    }
  }
  if (told > 0) status_.alignment = headings / told;
  if (status_.flockmates > 0) status_.cohesion = (centroid / status_.flockmates - own) / params_.flock_range;

  Eigen::Vector2d wanted = params_.w_alignment * status_.alignment + params_.w_cohesion * status_.cohesion +
                           params_.w_separation * status_.separation;
  const Eigen::Vector2d goal(params_.goal_x, params_.goal_y);
  if (goal.norm() > 1e-9) wanted += params_.w_goal * goal.normalized();
  wanted += proximity_repulsion(readings, params_.k_avoid);
  // Nothing to steer by: keep going the way it faces.
  if (wanted.norm() < 1e-6) wanted = heading;
  status_.wanted = wanted;
  status_.command = steer(params_.steering.max_speed * wanted.normalized(), yaw, params_.steering);

  FootBotActions actions;
  actions.left_wheel_speed = status_.command.wheels.left;
  actions.right_wheel_speed = status_.command.wheels.right;
  actions.rab_data = rab::encode(rab::kFootBot, index_);
  const double v = status_.command.velocity.speed;
  rab::encode_motion(actions.rab_data, {yaw, v * std::cos(yaw), v * std::sin(yaw), status_.flockmates});
  // green: heading within 30 degrees of the flockmates' mean; yellow otherwise; red: alone.
  const bool aligned = told > 0 && status_.alignment.norm() > 1e-9 &&
                       heading.dot(status_.alignment.normalized()) > std::cos(30.0 * 3.14159265358979323846 / 180);
  actions.leds.fill(status_.flockmates == 0 ? Rgb{255, 0, 0} : aligned ? Rgb{0, 255, 0} : Rgb{255, 255, 0});
  return actions;
}

std::unique_ptr<FootBotController> make_flocking(const std::map<std::string, double>& values,
                                                 const ControllerContext& context) {
  return std::make_unique<FlockingController>(flocking_params(values), context);
}

}  // namespace swarm::agent
