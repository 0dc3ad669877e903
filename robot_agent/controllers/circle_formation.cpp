#include "robot_agent/controllers/circle_formation.hpp"

#include <algorithm>
#include <cmath>

#include "robot_agent/controllers/param_fields.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

constexpr const char* kName = "spring_damper_circle";
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
// Closer than this to the centre a polar angle means nothing.
constexpr double kMinRho = 1e-3;

const std::vector<ParamField<CircleFormationParams>>& table() {
  using P = CircleFormationParams;
  static const std::vector<ParamField<P>> fields = concat(
      spring_damper_fields<P, &P::drive>(false),
      {
          {"radius", 0.1, 1000, "circle radius, m", [](P& p) -> double& { return p.radius; }},
          {"centre_x", -1e4, 1e4, "circle centre, x, m", [](P& p) -> double& { return p.centre_x; }},
          {"centre_y", -1e4, 1e4, "circle centre, y, m", [](P& p) -> double& { return p.centre_y; }},
          {"count", 0, 254,
           "N, the number of robots on the circle: links rest at the chord 2 radius sin(pi / N) (0 = each robot "
           "estimates N from its own two angular gaps)",
           [](P& p) -> double& { return p.count; }},
          {"k_radial", 0, 1000, "radial spring toward the circle, N/m", [](P& p) -> double& { return p.k_radial; }},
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

// Angle in [0, 2 pi).
double positive_angle(double angle) {
  double wrapped = std::fmod(angle, kTwoPi);
  if (wrapped < 0) wrapped += kTwoPi;
  return wrapped;
}

}  // namespace

CircleFormationParams default_circle_formation_params() {
  CircleFormationParams params;
  params.drive = default_spring_damper_params();
  params.radius = 2.0;
  params.centre_x = 0;
  params.centre_y = 0;
  params.count = 0;
  params.k_radial = 7.0;  // as stiff as the links (Table 3.1 set 1)
  params.k_avoid = 5.0;
  params.neighbour_timeout = 0.5;
  params.rate_filter = 0.3;
  return params;
}

std::vector<ParamInfo> circle_formation_param_infos() {
  return param_infos(table(), default_circle_formation_params());
}

CircleFormationParams circle_formation_params(const std::map<std::string, double>& values) {
  CircleFormationParams params = fill_params(table(), default_circle_formation_params(), values);
  params.count = std::round(params.count);
  return params;
}

CircleFormationController::CircleFormationController(const CircleFormationParams& params,
                                                     const ControllerContext& context)
    : params_(params),
      index_(rab::robot_index(context.robot_id)),
      clock_(context.tick_period),
      table_({params.neighbour_timeout, params.rate_filter, true}, index_),
      drive_(params.drive) {
  if (!(context.tick_period > 0)) {
    throw ParameterError(std::string("controller '") + kName + "': tick period must be positive");
  }
  if (!(params_.radius > 0)) throw ParameterError(std::string("controller '") + kName + "': radius must be positive");
}

FootBotActions CircleFormationController::step(const FootBotReadings& readings) {
  const StepClock::Step step = clock_.advance(readings.time);
  const std::vector<Neighbour>& known = table_.update(readings.rab, readings.pose, step);
  const Eigen::Vector2d centre(params_.centre_x, params_.centre_y);
  const Eigen::Vector2d own(readings.pose.x, readings.pose.y);
  const Eigen::Vector2d offset = own - centre;
  const double rho = offset.norm();
  // At the centre the outward direction is taken along the heading.
  const Eigen::Vector2d outward = rho > kMinRho
                                      ? Eigen::Vector2d(offset / rho)
                                      : Eigen::Vector2d(std::cos(readings.pose.yaw), std::sin(readings.pose.yaw));
  const double theta = std::atan2(outward.y(), outward.x());

  // The angular neighbours: the nearest polar angle counter-clockwise and clockwise.
  status_ = CircleFormationStatus{};
  status_.rho = rho;
  status_.theta = theta;
  const Neighbour* ahead = nullptr;
  const Neighbour* behind = nullptr;
  double gap_ahead = kTwoPi, gap_behind = kTwoPi;
  for (const Neighbour& neighbour : known) {
    const Eigen::Vector2d from_centre = neighbour.position - centre;
    if (from_centre.norm() <= kMinRho) continue;
    const double ccw = positive_angle(std::atan2(from_centre.y(), from_centre.x()) - theta);
    if (ccw <= 0) continue;  // exactly on my angle: neither side
    if (ccw < gap_ahead) {
      gap_ahead = ccw;
      ahead = &neighbour;
    }
    if (kTwoPi - ccw < gap_behind) {
      gap_behind = kTwoPi - ccw;
      behind = &neighbour;
    }
  }

  // The rest length: the chord between N equally spaced robots.
  double count = params_.count;
  if (count <= 0) count = ahead ? 2 * kTwoPi / (gap_ahead + gap_behind) : 1;
  SpringDamperParams law = params_.drive;
  law.d0 = 2 * params_.radius * std::sin(kPi / std::max(count, 2.0));
  status_.count = count;
  status_.rest_length = law.d0;
  status_.gap_ahead = gap_ahead;
  status_.gap_behind = gap_behind;

  std::vector<LinkForce> links;
  if (ahead) {
    status_.ahead = ahead->index;
    links.push_back({link_force(law, ahead->distance, ahead->rate), ahead->direction});  // eq. (14)
  }
  if (behind && behind != ahead) {
    status_.behind = behind->index;
    links.push_back({link_force(law, behind->distance, behind->rate), behind->direction});
  } else if (behind) {
    status_.behind = behind->index;  // a single neighbour is both, linked once
  }
  Eigen::Vector2d force = world_force(links);  // eqs. (16)-(17)
  force += params_.k_radial * (params_.radius - rho) * outward;
  force += proximity_repulsion(readings, params_.k_avoid);
  status_.total_force = force;

  status_.command = drive_.step(force, readings.pose.yaw, step.dt);  // eqs. (18), (19), (13)

  FootBotActions actions;
  actions.left_wheel_speed = status_.command.wheels.left;
  actions.right_wheel_speed = status_.command.wheels.right;
  actions.rab_data = rab::encode(rab::kFootBot, index_);
  const double v = status_.command.velocity.speed;
  rab::encode_motion(actions.rab_data,
                     {readings.pose.yaw, v * std::cos(readings.pose.yaw), v * std::sin(readings.pose.yaw),
                      static_cast<int>(std::min(std::round(count), 127.0))});
  // green: on the circle (within 5% of the radius) with both gaps within 10% of 2 pi / N; yellow otherwise.
  const double even = kTwoPi / count;
  const bool placed = ahead && std::abs(rho - params_.radius) <= 0.05 * params_.radius &&
                      std::abs(gap_ahead - even) <= 0.1 * even && std::abs(gap_behind - even) <= 0.1 * even;
  actions.leds.fill(placed ? Rgb{0, 255, 0} : Rgb{255, 255, 0});
  return actions;
}

std::unique_ptr<FootBotController> make_circle_formation(const std::map<std::string, double>& values,
                                                         const ControllerContext& context) {
  return std::make_unique<CircleFormationController>(circle_formation_params(values), context);
}

}  // namespace swarm::agent
