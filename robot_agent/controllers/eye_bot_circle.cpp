#include "robot_agent/controllers/eye_bot_circle.hpp"

#include <algorithm>
#include <cmath>

#include "robot_agent/controllers/param_table.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
// Below this distance from the centre the polar angle is meaningless; the eye-bot then leaves along +x.
constexpr double kMinRho = 1e-6;

const std::vector<ParamField<EyeBotCircleParams>>& table() {
  using P = EyeBotCircleParams;
  static const std::vector<ParamField<P>> fields = {
      {"altitude", 0.2, 100, "flight altitude, m", [](P& p) -> double& { return p.altitude; }},
      {"altitude_tolerance", 0.01, 10, "take-off ends within this of the altitude, m",
       [](P& p) -> double& { return p.altitude_tolerance; }},
      {"radius", 0.1, 1000, "circle radius, m", [](P& p) -> double& { return p.radius; }},
      {"orbit_speed", 0, 10, "tangential speed on the circle, counter-clockwise, m/s",
       [](P& p) -> double& { return p.orbit_speed; }},
      {"centre_x", -1e4, 1e4, "circle centre, x, m", [](P& p) -> double& { return p.centre_x; }},
      {"centre_y", -1e4, 1e4, "circle centre, y, m", [](P& p) -> double& { return p.centre_y; }},
      {"k_spacing", 0, 100,
       "tangential gain, 1/s: v_t = orbit_speed + k_spacing radius (gap_ahead - gap_behind) / 2",
       [](P& p) -> double& { return p.k_spacing; }},
      {"k_radial", 0, 100, "radial gain, 1/s: v_r = k_radial (radius - rho)",
       [](P& p) -> double& { return p.k_radial; }},
      {"max_speed", 0, 100, "horizontal speed command limit, m/s (0 = none)",
       [](P& p) -> double& { return p.max_speed; }},
      {"neighbour_timeout", 0, 10,
       "a neighbour whose packets stop is still counted for this long, s, its angle advancing at the orbit "
       "rate (0 = only the packets of this step)",
       [](P& p) -> double& { return p.neighbour_timeout; }},
  };
  return fields;
}

// Angle in [0, 2 pi).
double positive_angle(double angle) {
  double wrapped = std::fmod(angle, kTwoPi);
  if (wrapped < 0) wrapped += kTwoPi;
  return wrapped;
}

}  // namespace

EyeBotCircleParams default_eye_bot_circle_params() {
  EyeBotCircleParams params;
  params.altitude = 3.0;
  params.altitude_tolerance = 0.1;
  params.radius = 1.5;
  params.orbit_speed = 0.3;
  params.centre_x = 0;
  params.centre_y = 0;
  // Linearised, the gap rule is theta_i' = k_spacing (theta_{i+1} - 2 theta_i + theta_{i-1}) / 2 on the ring:
  // for 4 eye-bots the slowest spacing mode decays at k_spacing, 0.5 /s -> ~2 s time constant (the speed
  // clamp slows large corrections), far from the 0.1 s tick.
  params.k_spacing = 0.5;
  // 1 /s reaches the circle in a few seconds; the radius error left by the airframe's lag on a turning
  // velocity command is ~ orbit_speed^2 tau / (radius k_radial), a couple of cm, the same for every eye-bot.
  params.k_radial = 1.0;
  params.max_speed = 1.0;  // the eye-bot airframe's horizontal speed limit
  // Five ticks: with 20% packet loss and no memory the gaps jitter by +-5 degrees; a lost eye-bot is dropped
  // from the ring half a second later.
  params.neighbour_timeout = 0.5;
  return params;
}

std::vector<ParamInfo> eye_bot_circle_param_infos() {
  return param_infos(table(), default_eye_bot_circle_params());
}

EyeBotCircleParams eye_bot_circle_params(const std::map<std::string, double>& values) {
  return fill_params(table(), default_eye_bot_circle_params(), values);
}

EyeBotCircleController::EyeBotCircleController(const EyeBotCircleParams& params,
                                               const ControllerContext& context)
    : params_(params), tick_period_(context.tick_period), index_(rab::robot_index(context.robot_id)) {
  if (!(tick_period_ > 0)) throw ParameterError("controller 'eye_bot_circle': tick period must be positive");
}

EyeBotActions EyeBotCircleController::step(const EyeBotReadings& readings) {
  // The controller's clock: the time between readings, or the tick period when readings.time does not advance;
  // after a long gap (a pause) the remembered neighbours are stale.
  if (has_previous_) {
    const double elapsed = readings.time - previous_time_;
    if (elapsed > 10 * tick_period_) tracks_.clear();
    now_ += elapsed > 0 && elapsed <= 10 * tick_period_ ? elapsed : tick_period_;
  }
  previous_time_ = readings.time;
  has_previous_ = true;

  if (!circling_ && readings.flight_state == FlightState::Flying &&
      std::abs(readings.altitude - params_.altitude) <= params_.altitude_tolerance) {
    circling_ = true;
  }
  EyeBotActions actions = circling_ ? circle(readings) : take_off(readings);
  actions.rab_data = rab::encode(rab::kEyeBot, index_);
  actions.leds.fill(circling_ ? Rgb{0, 0, 255} : Rgb{255, 255, 0});  // blue circling, yellow taking off
  return actions;
}

EyeBotActions EyeBotCircleController::take_off(const EyeBotReadings& readings) {
  // Straight up from where the eye-bot was when it started.
  if (!has_take_off_point_) {
    take_off_x_ = readings.x;
    take_off_y_ = readings.y;
    has_take_off_point_ = true;
  }
  status_ = EyeBotCircleStatus{};
  EyeBotActions actions;
  actions.mode = FlightMode::GoTo;
  actions.x = take_off_x_;
  actions.y = take_off_y_;
  actions.z = params_.altitude;
  actions.yaw = readings.yaw;
  return actions;
}

EyeBotActions EyeBotCircleController::circle(const EyeBotReadings& readings) {
  const double dx = readings.x - params_.centre_x;
  const double dy = readings.y - params_.centre_y;
  const double rho = std::hypot(dx, dy);
  const double theta = rho > kMinRho ? std::atan2(dy, dx) : 0.0;

  // Neighbours' polar angles, from range and bearings (3D: the horizontal distance is range cos(vb)).
  for (const RabReading& packet : readings.rab) {
    const auto sender = rab::decode(packet.data);
    if (!sender || sender->kind != rab::kEyeBot || sender->index == index_) continue;
    const double horizontal = packet.range * std::cos(packet.vertical_bearing);
    const double direction = readings.yaw + packet.horizontal_bearing;
    const double nx = dx + horizontal * std::cos(direction);
    const double ny = dy + horizontal * std::sin(direction);
    if (std::hypot(nx, ny) <= kMinRho) continue;  // at the centre: no angle
    tracks_[sender->index] = {std::atan2(ny, nx), now_};
  }

  double gap_ahead = kTwoPi;
  double gap_behind = kTwoPi;
  int neighbours = 0;
  const double orbit_rate = params_.orbit_speed / params_.radius;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    const double age = now_ - it->second.heard_at;
    if (age > params_.neighbour_timeout + 1e-9) {
      it = tracks_.erase(it);
      continue;
    }
    const double angle = it->second.angle + orbit_rate * age;  // a remembered one is assumed to keep orbiting
    ++it;
    const double ahead = positive_angle(angle - theta);
    if (ahead <= 0) continue;  // exactly on my angle: neither ahead nor behind
    ++neighbours;
    gap_ahead = std::min(gap_ahead, ahead);
    gap_behind = std::min(gap_behind, kTwoPi - ahead);
  }

  double tangential = params_.orbit_speed;
  if (neighbours > 0) {
    tangential += params_.k_spacing * params_.radius * (gap_ahead - gap_behind) / 2;
    // Never backwards and never more than twice the orbit speed, so the ring keeps turning one way.
    tangential = std::clamp(tangential, 0.0, 2 * params_.orbit_speed);
  }
  const double radial = params_.k_radial * (params_.radius - rho);

  const double cos_theta = std::cos(theta);
  const double sin_theta = std::sin(theta);
  double vx = radial * cos_theta - tangential * sin_theta;  // v_r e_rho + v_t e_theta
  double vy = radial * sin_theta + tangential * cos_theta;
  const double speed = std::hypot(vx, vy);
  if (params_.max_speed > 0 && speed > params_.max_speed) {
    vx *= params_.max_speed / speed;
    vy *= params_.max_speed / speed;
  }

  status_.circling = true;
  status_.rho = rho;
  status_.theta = theta;
  status_.neighbours = neighbours;
  status_.gap_ahead = gap_ahead;
  status_.gap_behind = gap_behind;
  status_.tangential_speed = tangential;
  status_.radial_speed = radial;

  EyeBotActions actions;
  actions.mode = FlightMode::Velocity;
  actions.x = readings.x;
  actions.y = readings.y;
  actions.z = params_.altitude;
  actions.vx = vx;
  actions.vy = vy;
  actions.yaw = readings.yaw;
  return actions;
}

std::unique_ptr<EyeBotController> make_eye_bot_circle(const std::map<std::string, double>& values,
                                                       const ControllerContext& context) {
  return std::make_unique<EyeBotCircleController>(eye_bot_circle_params(values), context);
}

}  // namespace swarm::agent
