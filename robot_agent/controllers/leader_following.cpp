#include "robot_agent/controllers/leader_following.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "robot_agent/controllers/param_fields.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

constexpr const char* kName = "spring_damper_leader";
constexpr double kPi = 3.14159265358979323846;
constexpr double kInPlaceTolerance = 0.1;

const std::vector<ParamField<LeaderFollowingParams>>& table() {
  using P = LeaderFollowingParams;
  static const std::vector<ParamField<P>> fields = concat(
      spring_damper_fields<P, &P::drive>(true),
      {
          {"sensing_range", 0.2, 100, "followers link only to foot-bots within this range, m; above d0",
           [](P& p) -> double& { return p.sensing_range; }},
          {"leader_id", 0, 254, "index of the leader (the trailing digits of its id: fb0 -> 0)",
           [](P& p) -> double& { return p.leader_id; }},
          {"leader_vx", -1, 1, "the leader's path velocity, x, m/s, world frame",
           [](P& p) -> double& { return p.leader_vx; }},
          {"leader_vy", -1, 1, "the leader's path velocity, y, m/s, world frame",
           [](P& p) -> double& { return p.leader_vy; }},
          {"leader_start", 0, 1e6, "the leader sets off at this simulated time, s",
           [](P& p) -> double& { return p.leader_start; }},
          {"leader_stop", 0, 1e6, "the leader stops at this simulated time, s (0 = never)",
           [](P& p) -> double& { return p.leader_stop; }},
          {"leader_accel", 0, 10,
           "the leader speeds up from rest (and slows down to leader_stop) at this, m/s^2 (0 = at once)",
           [](P& p) -> double& { return p.leader_accel; }},
          {"leader_turn_gain", 0, 100, "the leader's yaw rate per radian of heading error, 1/s",
           [](P& p) -> double& { return p.leader_turn_gain; }},
          {"feedforward", 0, 1,
           "extension: followers add (2 m_w + m_r) drag feedforward v_ref, v_ref the mean velocity their links "
           "broadcast (0 = off; 1 cancels the drag of a formation moving as one)",
           [](P& p) -> double& { return p.feedforward; }},
          {"k_rejoin", 0, 100,
           "extension: pull, N, of a follower whose links do not lead to the leader (hop count lost) toward the "
           "nearest robot it hears that is not lost (0 = off)",
           [](P& p) -> double& { return p.k_rejoin; }},
          {"k_avoid", 0, 1000, "extension: repulsion from proximity readings, N per unit reading (0 = off)",
           [](P& p) -> double& { return p.k_avoid; }},
          {"neighbour_timeout", 0, 10,
           "extension: a foot-bot whose packets stop is kept (moved on with the velocity it told) for this long, s",
           [](P& p) -> double& { return p.neighbour_timeout; }},
          {"rate_filter", 0, 10,
           "extension: time constant of the low-pass on the measured d/dt(d_ij) of eq. (14), s (0 = raw)",
           [](P& p) -> double& { return p.rate_filter; }},
      });
  return fields;
}

}  // namespace

LeaderFollowingParams default_leader_following_params() {
  LeaderFollowingParams params;
  params.drive = default_spring_damper_params();
  params.sensing_range = 3.0;  // the range-and-bearing range: nearest and second-nearest, whatever the distance
  params.leader_id = 0;
  params.leader_vx = 0.1;
  params.leader_vy = 0;
  params.leader_start = 30;
  params.leader_stop = 0;
  params.leader_accel = 0.01;  // 10 s to 0.1 m/s
  params.leader_turn_gain = 2.0;
  params.feedforward = 1.0;
  params.k_rejoin = 0.5;
  params.k_avoid = 5.0;
  params.neighbour_timeout = 0.5;
  params.rate_filter = 0.3;
  return params;
}

std::vector<ParamInfo> leader_following_param_infos() {
  return param_infos(table(), default_leader_following_params());
}

void validate(const LeaderFollowingParams& params) {
  if (!(params.sensing_range > params.drive.d0)) {
    std::ostringstream message;
    message << "controller '" << kName << "': sensing_range = " << params.sensing_range
            << " must be greater than d0 = " << params.drive.d0;
    throw ParameterError(message.str());
  }
}

LeaderFollowingParams leader_following_params(const std::map<std::string, double>& values) {
  LeaderFollowingParams params = fill_params(table(), default_leader_following_params(), values);
  params.leader_id = std::round(params.leader_id);
  validate(params);
  return params;
}

LeaderFollowingController::LeaderFollowingController(const LeaderFollowingParams& params,
                                                     const ControllerContext& context)
    : params_(params),
      index_(rab::robot_index(context.robot_id)),
      leader_(index_ == static_cast<int>(std::lround(params.leader_id))),
      clock_(context.tick_period),
      table_({params.neighbour_timeout, params.rate_filter, true}, index_),
      drive_(params.drive) {
  validate(params_);
  if (!(context.tick_period > 0)) {
    throw ParameterError(std::string("controller '") + kName + "': tick period must be positive");
  }
}

FootBotActions LeaderFollowingController::step(const FootBotReadings& readings) {
  const StepClock::Step step = clock_.advance(readings.time);
  const std::vector<Neighbour>& known = table_.update(readings.rab, readings.pose, step);
  status_ = LeaderFollowingStatus{};
  status_.leader = leader_;
  status_.hops = leader_ ? 0 : kLostHops;
  const BodyVelocity velocity = leader_ ? lead(readings, readings.time) : follow(readings, known, step.dt);
  status_.velocity = velocity;

  const WheelSpeeds wheels = wheel_speeds(params_.drive, velocity.speed, velocity.yaw_rate);  // eq. (13)
  FootBotActions actions;
  actions.left_wheel_speed = wheels.left;
  actions.right_wheel_speed = wheels.right;
  actions.rab_data = rab::encode(rab::kFootBot, index_);
  const double yaw = readings.pose.yaw;
  rab::encode_motion(actions.rab_data,
                     {yaw, velocity.speed * std::cos(yaw), velocity.speed * std::sin(yaw), status_.hops});
  const double d0 = params_.drive.d0;
  bool in_place = !status_.links.empty();
  for (const double length : status_.link_lengths)
    in_place = in_place && std::abs(length - d0) <= kInPlaceTolerance * d0;
  // blue: the leader; green: a follower with both links within 10% of d0; yellow otherwise.
  actions.leds.fill(leader_ ? Rgb{0, 0, 255} : in_place ? Rgb{0, 255, 0} : Rgb{255, 255, 0});
  return actions;
}

BodyVelocity LeaderFollowingController::lead(const FootBotReadings& readings, double now) {
  const Eigen::Vector2d path(params_.leader_vx, params_.leader_vy);
  const double speed = path.norm();
  if (speed < kStopSpeed) return {};
  const bool moving = now >= params_.leader_start && (params_.leader_stop <= 0 || now < params_.leader_stop);
  const bool stopped = params_.leader_stop > 0 && now >= params_.leader_stop;
  if (stopped) return {};
  const double error = wrap_angle(std::atan2(path.y(), path.x()) - readings.pose.yaw);
  BodyVelocity velocity;
  velocity.yaw_rate = params_.leader_turn_gain * error;
  if (params_.drive.max_turn_rate > 0) {
    velocity.yaw_rate = std::clamp(velocity.yaw_rate, -params_.drive.max_turn_rate, params_.drive.max_turn_rate);
  }
  if (moving) {
    // Slow down for what the front sensors see, to a stop at contact.
    double blocked = 0;
    for (const ProximityReading& proximity : readings.proximity) {
      if (std::abs(wrap_angle(proximity.angle)) <= kPi / 4) blocked = std::max(blocked, proximity.value);
    }
    double ramped = speed;
    if (params_.leader_accel > 0) {
      ramped = std::min(ramped, params_.leader_accel * (now - params_.leader_start));
      if (params_.leader_stop > 0) ramped = std::min(ramped, params_.leader_accel * (params_.leader_stop - now));
    }
    velocity.speed = std::max(0.0, ramped) * std::max(0.0, std::cos(error)) * (1 - blocked);
  }
  return saturate_wheels(params_.drive, velocity);
}

BodyVelocity LeaderFollowingController::follow(const FootBotReadings& readings, const std::vector<Neighbour>& known,
                                               double dt) {
  // The nearest and second-nearest foot-bots within sensing range.
  std::vector<const Neighbour*> candidates;
  for (const Neighbour& neighbour : known) {
    if (neighbour.distance <= params_.sensing_range) candidates.push_back(&neighbour);
  }
  const std::size_t count = std::min<std::size_t>(2, candidates.size());
  std::partial_sort(candidates.begin(), candidates.begin() + static_cast<long>(count), candidates.end(),
                    [](const Neighbour* a, const Neighbour* b) {
                      return a->distance < b->distance || (a->distance == b->distance && a->index < b->index);
                    });
  std::vector<LinkForce> links;
  Eigen::Vector2d reference(0, 0);
  int told = 0;
  int hops = kLostHops;
  for (std::size_t i = 0; i < count; ++i) {
    const Neighbour& link = *candidates[i];
    links.push_back({link_force(params_.drive, link.distance, link.rate), link.direction});  // eq. (14)
    status_.links.push_back(link.index);
    status_.link_lengths.push_back(link.distance);
    if (link.motion) {
      reference += Eigen::Vector2d(link.motion->vx, link.motion->vy);
      ++told;
      hops = std::min(hops, link.motion->count + 1);
    }
  }
  status_.hops = std::min(hops, kLostHops);
  if (told > 0) reference /= told;
  status_.reference_velocity = reference;

  Eigen::Vector2d force = world_force(links);  // eqs. (16)-(17)
  force += drive_mass(params_.drive) * params_.drive.drag * params_.feedforward * reference;
  force += proximity_repulsion(readings, params_.k_avoid);

  // Extension: a lost follower heads for the nearest robot it hears that is not lost.
  if (status_.hops >= kLostHops && params_.k_rejoin > 0) {
    const Neighbour* nearest = nullptr;
    for (const Neighbour& neighbour : known) {
      if (neighbour.motion && neighbour.motion->count < kLostHops &&
          (!nearest || neighbour.distance < nearest->distance)) {
        nearest = &neighbour;
      }
    }
    if (nearest) {
      status_.rejoining = true;
      force += params_.k_rejoin * Eigen::Vector2d(std::cos(nearest->direction), std::sin(nearest->direction));
    }
  }
  status_.total_force = force;
  return drive_.step(force, readings.pose.yaw, dt).velocity;  // eqs. (18), (19)
}

std::unique_ptr<FootBotController> make_leader_following(const std::map<std::string, double>& values,
                                                         const ControllerContext& context) {
  return std::make_unique<LeaderFollowingController>(leader_following_params(values), context);
}

}  // namespace swarm::agent
