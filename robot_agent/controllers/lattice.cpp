#include "robot_agent/controllers/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "robot_agent/controllers/param_fields.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

constexpr const char* kName = "spring_damper_lattice";
// Link lengths within this fraction of d0 count as "in place" for the LEDs.
constexpr double kInPlaceTolerance = 0.1;

const std::vector<ParamField<LatticeParams>>& table() {
  using P = LatticeParams;
  static const std::vector<ParamField<P>> fields =
      concat(spring_damper_fields<P, &P::drive>(true),
             {
                 {"sensing_range", 0.2, 200,
                  "SR of eq. (15), m: links to every foot-bot within it; d0 < SR < d0 sqrt(3) (the thesis: 1.2 d0)",
                  [](P& p) -> double& { return p.sensing_range; }},
                 {"k_aggregate", 0, 100,
                  "extension: pull toward the centroid of the foot-bots heard, at most this many N, on robots with "
                  "fewer than aggregate_below links (0 = the pure law)",
                  [](P& p) -> double& { return p.k_aggregate; }},
                 {"aggregate_below", 0, 100,
                  "extension: the k_aggregate pull acts on robots with fewer links than this (2: only near-isolated "
                  "ones; 6: the whole border of the mesh)",
                  [](P& p) -> double& { return p.aggregate_below; }},
                 {"k_avoid", 0, 1000, "extension: repulsion from proximity readings, N per unit reading (0 = off)",
                  [](P& p) -> double& { return p.k_avoid; }},
                 {"neighbour_timeout", 0, 10,
                  "extension: a foot-bot whose packets stop is kept where it was last heard for this long, s",
                  [](P& p) -> double& { return p.neighbour_timeout; }},
                 {"rate_filter", 0, 10,
                  "extension: time constant of the low-pass on the measured d/dt(d_ij) of eq. (14), s (0 = raw)",
                  [](P& p) -> double& { return p.rate_filter; }},
             });
  return fields;
}

}  // namespace

LatticeParams default_lattice_params() {
  LatticeParams params;
  params.drive = default_spring_damper_params();  // Table 3.1 set 1 and the line's drive extensions
  params.sensing_range = 1.2;                     // 1.2 d0, the thesis' example
  params.k_aggregate = 0.2;
  params.aggregate_below = 6;
  params.k_avoid = 5.0;  // as the line: 5 N at contact
  params.neighbour_timeout = 0.5;
  params.rate_filter = 0.3;
  return params;
}

std::vector<ParamInfo> lattice_param_infos() { return param_infos(table(), default_lattice_params()); }

void validate(const LatticeParams& params) {
  const double d0 = params.drive.d0;
  if (!(params.sensing_range > d0) || !(params.sensing_range < d0 * std::sqrt(3.0))) {
    std::ostringstream message;
    message << "controller '" << kName << "': sensing_range = " << params.sensing_range
            << " must lie strictly between d0 = " << d0 << " and d0 sqrt(3) = " << d0 * std::sqrt(3.0)
            << " (eq. 15: links to nearest neighbours only)";
    throw ParameterError(message.str());
  }
}

LatticeParams lattice_params(const std::map<std::string, double>& values) {
  LatticeParams params = fill_params(table(), default_lattice_params(), values);
  validate(params);
  return params;
}

LatticeController::LatticeController(const LatticeParams& params, const ControllerContext& context)
    : params_(params),
      index_(rab::robot_index(context.robot_id)),
      clock_(context.tick_period),
      table_({params.neighbour_timeout, params.rate_filter, true}, index_),
      drive_(params.drive) {
  validate(params_);
  if (!(context.tick_period > 0))
    throw ParameterError(std::string("controller '") + kName + "': tick period must be positive");
}

FootBotActions LatticeController::step(const FootBotReadings& readings) {
  const StepClock::Step step = clock_.advance(readings.time);
  const std::vector<Neighbour>& known = table_.update(readings.rab, readings.pose, step);
  const Eigen::Vector2d own(readings.pose.x, readings.pose.y);
  const double d0 = params_.drive.d0;

  // eq. (15): a link to every foot-bot within SR; eq. (14) per link, summed by eqs. (16)-(17).
  status_ = LatticeStatus{};
  status_.heard = static_cast<int>(known.size());
  std::vector<LinkForce> links;
  Eigen::Vector2d centroid(0, 0);
  for (const Neighbour& neighbour : known) {
    centroid += neighbour.position / static_cast<double>(known.size());
    if (neighbour.distance > params_.sensing_range) continue;
    links.push_back({link_force(params_.drive, neighbour.distance, neighbour.rate), neighbour.direction});
    status_.links.push_back(neighbour.index);
    status_.link_lengths.push_back(neighbour.distance);
  }
  status_.link_force = world_force(links);
  Eigen::Vector2d force = status_.link_force;

  // Extension: aggregation of robots with few links toward the centroid of all those heard.
  if (!known.empty() && static_cast<double>(links.size()) < params_.aggregate_below) {
    const Eigen::Vector2d to_centroid = centroid - own;
    force += params_.k_aggregate * to_centroid / std::max(to_centroid.norm(), 1.0);
  }
  // Extension: obstacle avoidance.
  force += proximity_repulsion(readings, params_.k_avoid);
  status_.total_force = force;

  status_.command = drive_.step(force, readings.pose.yaw, step.dt);  // eqs. (18), (19), (13)

  FootBotActions actions;
  actions.left_wheel_speed = status_.command.wheels.left;
  actions.right_wheel_speed = status_.command.wheels.right;
  actions.rab_data = rab::encode(rab::kFootBot, index_);
  const double v = status_.command.velocity.speed;
  rab::encode_motion(actions.rab_data, {readings.pose.yaw, v * std::cos(readings.pose.yaw),
                                        v * std::sin(readings.pose.yaw), static_cast<int>(links.size())});
  bool in_place = !links.empty();
  for (const double length : status_.link_lengths)
    in_place = in_place && std::abs(length - d0) <= kInPlaceTolerance * d0;
  // red: no link; green: every link within 10% of d0; yellow otherwise.
  actions.leds.fill(links.empty() ? Rgb{255, 0, 0} : in_place ? Rgb{0, 255, 0} : Rgb{255, 255, 0});
  return actions;
}

std::unique_ptr<FootBotController> make_lattice(const std::map<std::string, double>& values,
                                                const ControllerContext& context) {
  return std::make_unique<LatticeController>(lattice_params(values), context);
}

}  // namespace swarm::agent
