#include "robot_agent/controllers/aggregation.hpp"

#include <algorithm>
#include <cmath>

#include "robot_agent/controllers/param_fields.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

constexpr const char* kName = "aggregation";

const std::vector<ParamField<AggregationParams>>& table() {
  using P = AggregationParams;
  static const std::vector<ParamField<P>> fields = concat(
      steering_fields<P, &P::steering>(),
      {
          {"gain", 0, 100, "wanted velocity per metre to the centroid of the foot-bots heard, 1/s",
           [](P& p) -> double& { return p.gain; }},
          {"stop_distance", 0, 100, "a robot within this of the centroid of those it hears stops, m",
           [](P& p) -> double& { return p.stop_distance; }},
          {"blocked_reading", 0.01, 1,
           "proximity reading at which motion toward the obstacle is removed entirely (proportionally below)",
           [](P& p) -> double& { return p.blocked_reading; }},
          {"min_progress", 0, 1,
           "a robot stops when the obstacles leave it less than this fraction of the speed it wants",
           [](P& p) -> double& { return p.min_progress; }},
          {"neighbour_timeout", 0, 10, "a foot-bot whose packets stop is kept where it was last heard for this long, s",
           [](P& p) -> double& { return p.neighbour_timeout; }},
      });
  return fields;
}

}  // namespace

AggregationParams default_aggregation_params() {
  AggregationParams params;
  params.steering = default_steering_params();
  params.steering.max_speed = 0.15;
  params.gain = 0.5;
  params.stop_distance = 0.1;
  params.blocked_reading = 0.5;
  params.min_progress = 0.2;
  params.neighbour_timeout = 0.5;
  return params;
}

std::vector<ParamInfo> aggregation_param_infos() { return param_infos(table(), default_aggregation_params()); }

AggregationParams aggregation_params(const std::map<std::string, double>& values) {
  return fill_params(table(), default_aggregation_params(), values);
}

Eigen::Vector2d slide_along_obstacles(const Eigen::Vector2d& velocity, const FootBotReadings& readings,
                                      double blocked_reading) {
  Eigen::Vector2d out = velocity;
  for (const ProximityReading& proximity : readings.proximity) {
    if (proximity.value <= 0) continue;
    const double angle = readings.pose.yaw + proximity.angle;
    const Eigen::Vector2d toward(std::cos(angle), std::sin(angle));
    const double into = out.dot(toward);
    if (into > 0) out -= std::min(1.0, proximity.value / blocked_reading) * into * toward;
  }
  return out;
}

AggregationController::AggregationController(const AggregationParams& params, const ControllerContext& context)
    : params_(params),
      index_(rab::robot_index(context.robot_id)),
      clock_(context.tick_period),
      table_({params.neighbour_timeout, 0, false}, index_) {
  if (!(context.tick_period > 0)) {
    throw ParameterError(std::string("controller '") + kName + "': tick period must be positive");
  }
}

FootBotActions AggregationController::step(const FootBotReadings& readings) {
  const StepClock::Step step = clock_.advance(readings.time);
  const std::vector<Neighbour>& known = table_.update(readings.rab, readings.pose, step);
  const Eigen::Vector2d own(readings.pose.x, readings.pose.y);

  status_ = AggregationStatus{};
  status_.heard = static_cast<int>(known.size());
  Eigen::Vector2d wanted(0, 0);
  if (!known.empty()) {
    Eigen::Vector2d centroid(0, 0);
    for (const Neighbour& neighbour : known) centroid += neighbour.position;
    centroid /= static_cast<double>(known.size());
    status_.centroid = centroid;
    const Eigen::Vector2d to_centroid = centroid - own;
    if (to_centroid.norm() > params_.stop_distance) wanted = params_.gain * to_centroid;
  }
  const Eigen::Vector2d free = slide_along_obstacles(wanted, readings, params_.blocked_reading);
  wanted = free.norm() < params_.min_progress * wanted.norm() ? Eigen::Vector2d(0, 0) : free;
  status_.wanted = wanted;
  status_.stopped = wanted.norm() < kStopSpeed;
  status_.command = steer(wanted, readings.pose.yaw, params_.steering);

  FootBotActions actions;
  actions.left_wheel_speed = status_.command.wheels.left;
  actions.right_wheel_speed = status_.command.wheels.right;
  actions.rab_data = rab::encode(rab::kFootBot, index_);
  const double v = status_.command.velocity.speed;
  const double yaw = readings.pose.yaw;
  rab::encode_motion(actions.rab_data, {yaw, v * std::cos(yaw), v * std::sin(yaw), status_.heard});
  // green: stopped in the cluster; yellow: moving; red: alone.
  actions.leds.fill(known.empty() ? Rgb{255, 0, 0} : status_.stopped ? Rgb{0, 255, 0} : Rgb{255, 255, 0});
  return actions;
}

std::unique_ptr<FootBotController> make_aggregation(const std::map<std::string, double>& values,
                                                    const ControllerContext& context) {
  return std::make_unique<AggregationController>(aggregation_params(values), context);
}

}  // namespace swarm::agent
