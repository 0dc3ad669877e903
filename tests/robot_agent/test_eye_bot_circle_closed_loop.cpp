// Closed loop without the world server: 4 "eye_bot_circle" controllers fly points in a tiny fake world inside
// this test; they must take off to 3 m and spread evenly on the circle, keep orbiting, and re-space when one
// is lost.
//
// The fake world: eye-bots are points whose horizontal velocity follows the command with a first-order lag
// (tau 0.3 s, at most 1 m/s; GoTo commands 1 /s times the position error) and whose altitude moves toward the
// commanded one at at most 1 m/s; flight_state is Flying above 0.05 m. Tick 0.1 s; commands from tick k's
// readings act from tick k to k+1. Range-and-bearing is exact, 3D, between eye-bots within 3 m, payloads from
// the sender's previous actions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/eye_bot_circle.hpp"

namespace swarm::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTick = 0.1;
constexpr double kRabRange = 3.0;
constexpr double kLag = 0.3;          // s
constexpr double kMaxSpeed = 1.0;     // m/s, horizontal
constexpr double kMaxClimb = 1.0;     // m/s
constexpr double kGoToGain = 1.0;     // 1/s
constexpr double kAirborne = 0.05;    // m

double wrap(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }
double degrees(double radians) { return radians * 180 / kPi; }

struct Body {
  double x = 0, y = 0, z = 0, yaw = 0;
  double vx = 0, vy = 0;
  bool alive = true;
};

class FakeEyeBotWorld {
 public:
  FakeEyeBotWorld(const std::vector<Body>& starts, const EyeBotCircleParams& params) : bodies_(starts) {
    for (std::size_t i = 0; i < starts.size(); ++i) {
      ControllerContext context;
      context.robot_id = "eb" + std::to_string(i);
      context.tick_period = kTick;
      controllers_.push_back(std::make_unique<EyeBotCircleController>(params, context));
    }
    last_actions_.resize(starts.size());
  }

  void tick() {
    std::vector<EyeBotActions> actions(bodies_.size());
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      if (bodies_[i].alive) actions[i] = controllers_[i]->step(readings_for(i));
    }
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      if (bodies_[i].alive) fly(bodies_[i], actions[i]);
    }
    last_actions_ = actions;
    ++tick_;
  }

  void remove(std::size_t robot) { bodies_[robot].alive = false; }
  double time() const { return tick_ * kTick; }
  const std::vector<Body>& bodies() const { return bodies_; }
  const EyeBotCircleController& controller(std::size_t robot) const { return *controllers_[robot]; }

 private:
  EyeBotReadings readings_for(std::size_t self) const {
    const Body& me = bodies_[self];
    EyeBotReadings readings;
    readings.tick = tick_;
    readings.time = time();
    readings.x = me.x;
    readings.y = me.y;
    readings.z = me.z;
    readings.yaw = me.yaw;
    readings.altitude = me.z;
    readings.flight_state = me.z > kAirborne ? FlightState::Flying : FlightState::Landed;
    for (std::size_t other = 0; other < bodies_.size(); ++other) {
      const Body& them = bodies_[other];
      if (other == self || !them.alive) continue;
      const double dx = them.x - me.x, dy = them.y - me.y, dz = them.z - me.z;
      const double horizontal = std::hypot(dx, dy);
      const double range = std::hypot(horizontal, dz);
      if (range > kRabRange) continue;
      RabReading packet;
      packet.range = range;
      packet.horizontal_bearing = wrap(std::atan2(dy, dx) - me.yaw);
      packet.vertical_bearing = std::atan2(dz, horizontal);
      packet.data = last_actions_[other].rab_data;
      readings.rab.push_back(packet);
    }
    return readings;
  }

  static void fly(Body& body, const EyeBotActions& action) {
    double vx = 0, vy = 0, z_target = body.z;
    switch (action.mode) {
      case FlightMode::GoTo:
        vx = kGoToGain * (action.x - body.x);
        vy = kGoToGain * (action.y - body.y);
        z_target = action.z;
        break;
      case FlightMode::Velocity:
        vx = action.vx;
        vy = action.vy;
        z_target = action.z;
        break;
      case FlightMode::Land:
        z_target = 0;
        break;
      case FlightMode::Hold:
        break;
    }
    const double speed = std::hypot(vx, vy);
    if (speed > kMaxSpeed) {
      vx *= kMaxSpeed / speed;
      vy *= kMaxSpeed / speed;
    }
    const double blend = 1 - std::exp(-kTick / kLag);  // first-order lag, exact over the tick
    body.vx += blend * (vx - body.vx);
    body.vy += blend * (vy - body.vy);
    body.x += body.vx * kTick;
    body.y += body.vy * kTick;
    body.z = std::max(0.0, body.z + std::clamp(z_target - body.z, -kMaxClimb * kTick, kMaxClimb * kTick));
    body.yaw = action.yaw;
  }

  std::vector<Body> bodies_;
  std::vector<std::unique_ptr<EyeBotCircleController>> controllers_;
  std::vector<EyeBotActions> last_actions_;
  std::uint32_t tick_ = 0;
};

struct CircleMetrics {
  double worst_altitude_error = 0;  // m
  double radius_spread = 0;         // (max - min) / mean
  double mean_radius = 0;           // m
  double worst_gap_error = 0;       // rad, |gap - 2 pi / n|
  std::vector<double> angles;       // rad, by robot (alive ones)
};

CircleMetrics circle_metrics(const std::vector<Body>& bodies, double altitude) {
  CircleMetrics metrics;
  std::vector<double> radii;
  for (const Body& body : bodies) {
    if (!body.alive) continue;
    metrics.worst_altitude_error = std::max(metrics.worst_altitude_error, std::abs(body.z - altitude));
    radii.push_back(std::hypot(body.x, body.y));
    metrics.angles.push_back(std::atan2(body.y, body.x));
  }
  const auto [min_radius, max_radius] = std::minmax_element(radii.begin(), radii.end());
  for (const double r : radii) metrics.mean_radius += r / static_cast<double>(radii.size());
  metrics.radius_spread = (*max_radius - *min_radius) / metrics.mean_radius;
  std::vector<double> sorted = metrics.angles;
  std::sort(sorted.begin(), sorted.end());
  const double even = 2 * kPi / static_cast<double>(sorted.size());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double gap = i + 1 < sorted.size() ? sorted[i + 1] - sorted[i] : sorted[0] + 2 * kPi - sorted[i];
    metrics.worst_gap_error = std::max(metrics.worst_gap_error, std::abs(gap - even));
  }
  return metrics;
}

// On the circle (altitude, radius: the spread of the radii alone would accept the 0.5 m start), evenly spaced.
bool in_formation(const CircleMetrics& metrics, const EyeBotCircleParams& params) {
  return metrics.worst_altitude_error <= 0.1 && metrics.radius_spread < 0.05 &&
         std::abs(metrics.mean_radius - params.radius) <= 0.05 * params.radius &&
         metrics.worst_gap_error <= 10 * kPi / 180;
}

std::vector<Body> on_circle(const std::vector<double>& angles_deg, double radius) {
  const double yaws[] = {0.3, 1.2, -2.0, 2.5, -0.7};  // arbitrary headings: bearings are in each robot's frame
  std::vector<Body> bodies;
  for (std::size_t i = 0; i < angles_deg.size(); ++i) {
    Body body;
    body.x = radius * std::cos(angles_deg[i] * kPi / 180);
    body.y = radius * std::sin(angles_deg[i] * kPi / 180);
    body.yaw = yaws[i % 5];
    bodies.push_back(body);
  }
  return bodies;
}

// Runs `duration` s; returns the first time from which in_formation() held until the end (if it did).
std::optional<double> run_until_formed(FakeEyeBotWorld& world, double duration, const EyeBotCircleParams& params) {
  std::optional<double> since;
  const int ticks = static_cast<int>(std::lround(duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    if (!in_formation(circle_metrics(world.bodies(), params.altitude), params)) {
      since.reset();
    } else if (!since) {
      since = world.time();
    }
  }
  return since;
}

// Mean angular speed of each alive eye-bot about the centre over `duration` s, rad/s (unwrapped).
std::vector<double> angular_speeds(FakeEyeBotWorld& world, double duration) {
  std::vector<double> advanced(world.bodies().size(), 0);
  std::vector<double> previous;
  for (const Body& body : world.bodies()) previous.push_back(std::atan2(body.y, body.x));
  const int ticks = static_cast<int>(std::lround(duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    for (std::size_t i = 0; i < world.bodies().size(); ++i) {
      const double angle = std::atan2(world.bodies()[i].y, world.bodies()[i].x);
      advanced[i] += wrap(angle - previous[i]);
      previous[i] = angle;
    }
  }
  std::vector<double> speeds;
  for (std::size_t i = 0; i < world.bodies().size(); ++i) {
    if (world.bodies()[i].alive) speeds.push_back(advanced[i] / duration);
  }
  return speeds;
}

constexpr double kFormedBy = 40.0;   // s, the formation must hold from here...
constexpr double kRunFor = 60.0;     // s, ...to here
constexpr double kRespacedBy = 40.0; // s after the loss

void expect_formation(const CircleMetrics& metrics, const EyeBotCircleParams& params, const std::string& what) {
  EXPECT_LE(metrics.worst_altitude_error, 0.1) << what;
  EXPECT_LT(metrics.radius_spread, 0.05) << what;
  EXPECT_NEAR(metrics.mean_radius, params.radius, 0.05 * params.radius) << what;
  EXPECT_LE(degrees(metrics.worst_gap_error), 10.0) << what;
}

void check_circle_and_loss(const std::vector<Body>& starts, const std::string& name) {
  const EyeBotCircleParams params = default_eye_bot_circle_params();
  FakeEyeBotWorld world(starts, params);
  const std::optional<double> formed = run_until_formed(world, kRunFor, params);
  std::cout << name << ": 4 eye-bots formed at "
            << (formed ? std::to_string(*formed) + " s" : std::string("never")) << "\n";
  ASSERT_TRUE(formed.has_value()) << name;
  EXPECT_LE(*formed, kFormedBy) << name;
  const CircleMetrics four = circle_metrics(world.bodies(), params.altitude);
  std::cout << name << ": at " << kRunFor << " s worst gap error " << degrees(four.worst_gap_error)
            << " deg, radius " << four.mean_radius << " m, spread " << 100 * four.radius_spread
            << " %, worst altitude error " << four.worst_altitude_error << " m\n";
  expect_formation(four, params, name + ", 4 eye-bots");

  // Still orbiting, counter-clockwise, at about orbit_speed / radius.
  const double expected = params.orbit_speed / params.radius;
  for (const double speed : angular_speeds(world, 10.0)) EXPECT_NEAR(speed, expected, 0.1 * expected) << name;
  expect_formation(circle_metrics(world.bodies(), params.altitude), params, name + ", after orbiting");

  // One is lost: the other three re-space to 120 degrees and keep orbiting.
  world.remove(1);
  const std::optional<double> respaced = run_until_formed(world, kRespacedBy + 20.0, params);
  std::cout << name << ": 3 eye-bots re-spaced "
            << (respaced ? std::to_string(*respaced - (kRunFor + 10.0)) + " s after the loss" : std::string("never"))
            << "\n";
  ASSERT_TRUE(respaced.has_value()) << name;
  EXPECT_LE(*respaced - (kRunFor + 10.0), kRespacedBy) << name;
  const CircleMetrics three = circle_metrics(world.bodies(), params.altitude);
  std::cout << name << ": 3 eye-bots, worst gap error " << degrees(three.worst_gap_error) << " deg, radius "
            << three.mean_radius << " m, spread " << 100 * three.radius_spread << " %\n";
  ASSERT_EQ(three.angles.size(), 3u);
  expect_formation(three, params, name + ", 3 eye-bots");
  for (const double speed : angular_speeds(world, 10.0)) EXPECT_NEAR(speed, expected, 0.1 * expected) << name;
}

TEST(EyeBotCircleClosedLoop, ThesisStartSpreadsOrbitsAndRespaces) {
  // The thesis' start: (0.5, 0), (-0.5, 0), (0, 0.5), (0, -0.5), on the ground.
  check_circle_and_loss(on_circle({0, 180, 90, 270}, 0.5), "thesis start");
}

TEST(EyeBotCircleClosedLoop, UnequalStartSpreadsOrbitsAndRespaces) {
  check_circle_and_loss(on_circle({0, 30, 100, 250}, 1.0), "unequal start");
}

TEST(EyeBotCircleClosedLoop, TakesOffBeforeCircling) {
  const EyeBotCircleParams params = default_eye_bot_circle_params();
  FakeEyeBotWorld world(on_circle({0, 180, 90, 270}, 0.5), params);
  // 3 m at 1 m/s: not before ~2.9 s; meanwhile straight up.
  for (int k = 0; k < 25; ++k) {
    world.tick();
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_FALSE(world.controller(i).status().circling) << "tick " << k;
      EXPECT_NEAR(std::hypot(world.bodies()[i].x, world.bodies()[i].y), 0.5, 1e-9);
    }
  }
  for (int k = 0; k < 20; ++k) world.tick();
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(world.controller(i).status().circling);
}

TEST(EyeBotCircleClosedLoop, ALoneEyeBotOrbitsAlone) {
  const EyeBotCircleParams params = default_eye_bot_circle_params();
  FakeEyeBotWorld world(on_circle({45}, 0.5), params);
  for (int k = 0; k < 300; ++k) world.tick();
  const Body& body = world.bodies()[0];
  EXPECT_NEAR(std::hypot(body.x, body.y), params.radius, 0.05);
  EXPECT_NEAR(body.z, params.altitude, 0.1);
  const double expected = params.orbit_speed / params.radius;
  EXPECT_NEAR(angular_speeds(world, 10.0)[0], expected, 0.05 * expected);
}

}  // namespace
}  // namespace swarm::agent
