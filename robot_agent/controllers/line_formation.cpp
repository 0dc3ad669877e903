#include "robot_agent/controllers/line_formation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "robot_agent/controllers/param_table.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

// A gap between readings longer than this many tick periods (a pause, a restart) makes what is remembered of
// the neighbours stale: it is dropped, and d/dt(d_ij) restarts at 0 rather than spanning the gap.
constexpr double kMaxStepsBetweenReadings = 10;
// Link lengths within this fraction of d0 count as "in place" for the LEDs.
constexpr double kInPlaceTolerance = 0.1;

const std::vector<ParamField<LineFormationParams>>& table() {
  using P = LineFormationParams;
  static const std::vector<ParamField<P>> fields = {
      {"k", 0, 1000, "spring stiffness k of eq. (14), N/m (Table 3.1: 7 or 15)",
       [](P& p) -> double& { return p.drive.k; }},
      {"c", 0, 1000, "damping coefficient c of eq. (14), N s/m (Table 3.1: 1 or 1.5)",
       [](P& p) -> double& { return p.drive.c; }},
      {"lambda", 0, 1000, "turning gain lambda of eq. (19), beta' = -lambda F'_x",
       [](P& p) -> double& { return p.drive.lambda; }},
      {"d0", 0.2, 100, "spring rest length d0 of eq. (14), m: the spacing along the line",
       [](P& p) -> double& { return p.drive.d0; }},
      {"sensing_range", 0.2, 100,
       "links only to neighbours within this range, m; must exceed d0. The thesis' d0 < SR < d0 sqrt(3) is for "
       "lattices; a chain from random starts needs the whole range-and-bearing range",
       [](P& p) -> double& { return p.sensing_range; }},
      {"k_bend", 0, 1000,
       "extension: pull toward the midpoint of the two linked neighbours, N/m; straightens the chain (0 = off)",
       [](P& p) -> double& { return p.k_bend; }},
      {"k_avoid", 0, 1000,
       "extension: repulsion from proximity readings, N per unit reading (0 = off)",
       [](P& p) -> double& { return p.k_avoid; }},
      {"k_gather", 0, 100,
       "extension: pull of a robot missing a link toward (rendezvous_x, rendezvous_y), at most this many N "
       "(0 = off)",
       [](P& p) -> double& { return p.k_gather; }},
      {"rendezvous_x", -1e4, 1e4, "extension: rendezvous point of k_gather, x, m",
       [](P& p) -> double& { return p.rendezvous_x; }},
      {"rendezvous_y", -1e4, 1e4, "extension: rendezvous point of k_gather, y, m",
       [](P& p) -> double& { return p.rendezvous_y; }},
      {"neighbour_timeout", 0, 10,
       "extension: a neighbour whose packets stop is kept where it was last heard for this long, s; bridges "
       "dropped or occluded packets (0 = only the packets of this step)",
       [](P& p) -> double& { return p.neighbour_timeout; }},
      {"rate_filter", 0, 10,
       "extension: time constant of the low-pass on the measured d/dt(d_ij) of eq. (14), s (0 = the raw "
       "difference of two ranges)",
       [](P& p) -> double& { return p.rate_filter; }},
      {"drag", 0, 100, "extension: viscous drag on v_A in eq. (19), 1/s (0 = the printed law)",
       [](P& p) -> double& { return p.drive.drag; }},
      {"max_speed", 0, 10, "extension: |v_A| limit, m/s (0 = none)",
       [](P& p) -> double& { return p.drive.max_speed; }},
      {"max_turn_rate", 0, 100, "extension: |beta'| limit, rad/s (0 = none)",
       [](P& p) -> double& { return p.drive.max_turn_rate; }},
      {"max_wheel_speed", 0, 1000,
       "extension: wheel speed limit of eq. (13), rad/s, reached by slowing v_A and beta' together (0 = none)",
       [](P& p) -> double& { return p.drive.max_wheel_speed; }},
      {"wheel_mass", 0.001, 100, "m_w of eq. (19), kg (Table 3.1: 0.05)",
       [](P& p) -> double& { return p.drive.wheel_mass; }},
      {"body_mass", 0.001, 1000, "m_r of eq. (19), kg (Table 3.1: 0.4)",
       [](P& p) -> double& { return p.drive.body_mass; }},
      {"half_axle", 0.001, 10, "l of eq. (13), half the wheel track, m (Table 3.1: 0.058)",
       [](P& p) -> double& { return p.drive.half_axle; }},
      {"wheel_radius", 0.001, 10, "r of eq. (13), m (Table 3.1: 0.032)",
       [](P& p) -> double& { return p.drive.wheel_radius; }},
  };
  return fields;
}

struct Neighbour {
  double distance = 0;            // m, horizontal
  Eigen::Vector2d position{0, 0}; // world frame
  double direction = 0;           // alpha_ij, world frame
  rab::ChainView chain;           // what it says of its own links
  double rate = 0;                // d/dt of the distance, m/s
};

Rgb led_colour(const LineFormationStatus& status, double d0) {
  const bool has_lower = status.lower >= 0;
  const bool has_upper = status.upper >= 0;
  if (!has_lower && !has_upper) return {255, 0, 0};  // red: alone
  const auto in_place = [d0](double d) { return std::abs(d - d0) <= kInPlaceTolerance * d0; };
  const bool ok = (!has_lower || in_place(status.lower_distance)) && (!has_upper || in_place(status.upper_distance));
  return ok ? Rgb{0, 255, 0} : Rgb{255, 255, 0};  // green: every link within 10% of d0; yellow otherwise
}

}  // namespace

LineFormationParams default_line_formation_params() {
  LineFormationParams params;
  params.drive = default_spring_damper_params();
  params.sensing_range = 3.0;
  // Tuned with the closed-loop sweep (100 random starts of 4 foot-bots, both Table 3.1 sets, exact and
  // impaired range-and-bearing): k_bend 10 straightens every start; 1.5-3 leaves chains bent for minutes.
  params.k_bend = 10.0;
  // 5 N at contact (reading 1), the pull of a link stretched by 0.7 m at k 7: a robot yields before it pushes
  // through. The compressed springs keep linked robots apart, so in the formation runs it never acts.
  params.k_avoid = 5.0;
  // 0.1 N: joins every start whose range-and-bearing graph was disconnected (28 of 100), and shortens a finished
  // line by only k_gather / k (1.4% at k 7).
  params.k_gather = 0.1;
  params.rendezvous_x = 0;
  params.rendezvous_y = 0;
  // Five ticks: bridges dropped or occluded packets (20% loss made every run fail without it) but forgets a
  // dead robot quickly enough for the chain to close the gap.
  params.neighbour_timeout = 0.5;
  // 0.3 s takes the edge off the difference of two noisy ranges (2 cm noise -> 0.3 m/s raw) at a lag of 3 ticks.
  params.rate_filter = 0.3;
  return params;
}

std::vector<ParamInfo> line_formation_param_infos() {
  return param_infos(table(), default_line_formation_params());
}

void validate(const LineFormationParams& params) {
  if (!(params.sensing_range > params.drive.d0)) {
    std::ostringstream message;
    message << "controller 'spring_damper_line': sensing_range = " << params.sensing_range
            << " must be greater than d0 = " << params.drive.d0;
    throw ParameterError(message.str());
  }
}

LineFormationParams line_formation_params(const std::map<std::string, double>& values) {
  LineFormationParams params = fill_params(table(), default_line_formation_params(), values);
  validate(params);
  return params;
}

LineFormationController::LineFormationController(const LineFormationParams& params,
                                                 const ControllerContext& context)
    : params_(params),
      tick_period_(context.tick_period),
      index_(rab::robot_index(context.robot_id)),
      drive_(params.drive) {
  validate(params_);
  if (!(tick_period_ > 0)) throw ParameterError("controller 'spring_damper_line': tick period must be positive");
}

FootBotActions LineFormationController::step(const FootBotReadings& readings) {
  // The step length: the tick period, or the time between readings when that is consistent with it. After a
  // longer gap (a pause, a restart) what was remembered of the neighbours is stale.
  double dt = tick_period_;
  if (has_previous_) {
    const double elapsed = readings.time - previous_time_;
    if (elapsed > kMaxStepsBetweenReadings * tick_period_) {
      tracks_.clear();
    } else if (elapsed > 0) {
      dt = elapsed;
    }
    now_ += dt;
  }
  previous_time_ = readings.time;
  has_previous_ = true;

  const Eigen::Vector2d own(readings.pose.x, readings.pose.y);
  const double yaw = readings.pose.yaw;

  // Foot-bots heard this step, by index (the nearest one if an index is heard twice).
  std::map<int, Neighbour> heard;
  for (const RabReading& packet : readings.rab) {
    const auto sender = rab::decode(packet.data);
    if (!sender || sender->kind != rab::kFootBot || sender->index == index_) continue;
    Neighbour neighbour;
    neighbour.distance = packet.range * std::cos(packet.vertical_bearing);
    neighbour.direction = yaw + packet.horizontal_bearing;
    neighbour.position = own + neighbour.distance * Eigen::Vector2d(std::cos(neighbour.direction),
                                                                    std::sin(neighbour.direction));
    neighbour.chain = rab::decode_chain(packet.data);
    const auto [it, inserted] = heard.emplace(sender->index, neighbour);
    if (!inserted && neighbour.distance < it->second.distance) it->second = neighbour;
  }

  // Update the tracks. d/dt(d_ij) is the change of the measured distance since the neighbour was last heard
  // (the previous step, unless packets were lost), low-passed with the rate_filter time constant.
  const double smoothing = params_.rate_filter > 0 ? dt / (params_.rate_filter + dt) : 1.0;
  for (auto& [index, neighbour] : heard) {
    NeighbourTrack& track = tracks_[index];
    const double since = now_ - track.heard_at;
    if (track.known && since > 0) {
      const double raw_rate = (neighbour.distance - track.distance) / since;
      track.rate = track.has_rate ? track.rate + smoothing * (raw_rate - track.rate) : raw_rate;
      track.has_rate = true;
    }
    track.known = true;
    track.position = neighbour.position;
    track.distance = neighbour.distance;
    track.heard_at = now_;
    track.chain = neighbour.chain;
    neighbour.rate = track.has_rate ? track.rate : 0.0;
  }
  // Forget neighbours not heard for longer than neighbour_timeout; until then a neighbour whose packets are lost
  // (dropped, occluded) stays where it was last heard, with no relative speed, so one lost packet does not make
  // the robot link to the next index for one step and yank the chain.
  std::map<int, Neighbour> neighbours = heard;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    const NeighbourTrack& track = it->second;
    if (now_ - track.heard_at > params_.neighbour_timeout + 1e-9) {
      it = tracks_.erase(it);
      continue;
    }
    if (!heard.count(it->first)) {
      Neighbour remembered;
      const Eigen::Vector2d offset = track.position - own;
      remembered.distance = offset.norm();
      remembered.direction = std::atan2(offset.y(), offset.x());
      remembered.position = track.position;
      remembered.chain = track.chain;
      neighbours.emplace(it->first, remembered);
    }
    ++it;
  }

  // Chain links: the nearest index below and above mine among those within sensing range.
  const Neighbour* lower = nullptr;
  const Neighbour* upper = nullptr;
  status_ = LineFormationStatus{};
  for (const auto& [index, neighbour] : neighbours) {
    if (neighbour.distance > params_.sensing_range) continue;
    if (index < index_) {
      lower = &neighbour;  // ascending order: the last one below wins
      status_.lower = index;
      status_.lower_distance = neighbour.distance;
    } else if (!upper) {
      upper = &neighbour;
      status_.upper = index;
      status_.upper_distance = neighbour.distance;
    }
  }

  // eq. (14) per link, summed by eq. (16)-(17).
  std::vector<LinkForce> links;
  for (const Neighbour* link : {lower, upper}) {
    if (link) links.push_back({link_force(params_.drive, link->distance, link->rate), link->direction});
  }
  status_.link_force = world_force(links);
  Eigen::Vector2d force = status_.link_force;

  // Extension: bending. Each chain triple (a, b, c) has the energy (k_bend / 4) |p_a + p_c - 2 p_b|^2; its
  // gradient pulls the middle robot b toward the midpoint of a and c with k_bend (mid - p_b) and pushes each end
  // with half that the other way. The reactions make the bending forces sum to zero: without them a folded chain
  // (a "U" whose ends touch) is pushed as a whole and drives off for ever. This robot is the middle of
  // (lower, me, upper); it is an end of its neighbours' triples only when they say so in their payload (a triple
  // only one of its robots believes in would push the chain just as well), and it takes their bending vector
  // from it.
  Eigen::Vector2d bend(0, 0);
  if (lower && upper) bend = 0.5 * (lower->position + upper->position) - own;
  force += params_.k_bend * bend;
  const auto reaction = [&](const Neighbour* link, bool link_is_upper) {
    if (!link) return;
    const rab::ChainView& chain = link->chain;
    const int towards_me = link_is_upper ? chain.lower : chain.upper;
    if (towards_me != index_ || chain.lower < 0 || chain.upper < 0) return;
    force -= 0.5 * params_.k_bend * Eigen::Vector2d(chain.bend_x, chain.bend_y);
  };
  reaction(lower, false);
  reaction(upper, true);

  // Extension: obstacle avoidance, away from each proximity reading.
  for (const ProximityReading& proximity : readings.proximity) {
    const double angle = yaw + proximity.angle;
    force -= params_.k_avoid * proximity.value * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }

  // Extension: a robot missing a link drifts toward the rendezvous point (linear within 1 m, then constant).
  if (!lower || !upper) {
    const Eigen::Vector2d to_rendezvous = Eigen::Vector2d(params_.rendezvous_x, params_.rendezvous_y) - own;
    force += params_.k_gather * to_rendezvous / std::max(to_rendezvous.norm(), 1.0);
  }
  status_.total_force = force;

  // eqs. (18), (19), (13).
  status_.command = drive_.step(force, yaw, dt);

  FootBotActions actions;
  actions.left_wheel_speed = status_.command.wheels.left;
  actions.right_wheel_speed = status_.command.wheels.right;
  actions.rab_data = rab::encode(rab::kFootBot, index_);
  rab::encode_chain(actions.rab_data, {status_.lower, status_.upper, bend.x(), bend.y()});
  actions.leds.fill(led_colour(status_, params_.drive.d0));
  return actions;
}

std::unique_ptr<FootBotController> make_line_formation(const std::map<std::string, double>& values,
                                                        const ControllerContext& context) {
  return std::make_unique<LineFormationController>(line_formation_params(values), context);
}

}  // namespace swarm::agent
