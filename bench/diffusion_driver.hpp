#pragma once
// The benchmark's in-process driver: ARGoS's examples/controllers/footbot_diffusion, as a pure function from
// a foot-bot's proximity scan to its wheel speeds, applied to every robot of a World between two steps.
// It stands in for the agent processes so that the benchmark measures the world alone (no DDS).
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "scenario/scenario.hpp"
#include "world/world.hpp"

namespace swarm::bench {

struct DiffusionParams {
  double alpha_degrees = 7.5;  // half-width of the go-straight cone
  double delta = 0.1;          // largest mean proximity vector length that still goes straight
  double velocity = 5.0;       // cm/s of the driving wheel (ARGoS's SetLinearVelocity unit)
};

inline DiffusionParams default_diffusion() { return DiffusionParams{}; }

// The <params> of a footbot_diffusion controller; missing keys keep their defaults.
inline DiffusionParams diffusion_params(const scenario::ControllerDef& def) {
  DiffusionParams params = default_diffusion();
  auto read = [&](const char* key, double& value) {
    const auto it = def.params.find(key);
    if (it == def.params.end()) return;
    std::size_t used = 0;
    value = std::stod(it->second, &used);
    if (used != it->second.size() || !std::isfinite(value)) {
      throw std::invalid_argument("footbot_diffusion: " + std::string(key) + "=\"" + it->second +
                                  "\" is not a finite number");
    }
  };
  read("alpha", params.alpha_degrees);
  read("delta", params.delta);
  read("velocity", params.velocity);
  return params;
}

// CFootBotDiffusion::ControlStep: the mean of the 24 vectors (value_i, angle_i); go straight when its angle is
// within [-alpha, alpha] and its length is below delta, else turn away from it by stopping the wheel on the
// far side (obstacle to the left, angle > 0: the right wheel stops and the robot turns clockwise). As in
// ARGoS, an obstacle seen anywhere outside the cone (even behind) makes the robot turn.
inline world::WheelSpeeds diffusion_step(const DiffusionParams& params, const world::ProximityScan& scan,
                                         double wheel_radius) {
  double x = 0, y = 0;
  for (std::size_t i = 0; i < scan.value.size(); ++i) {
    x += scan.value[i] * std::cos(scan.angle[i]);
    y += scan.value[i] * std::sin(scan.angle[i]);
  }
  x /= static_cast<double>(scan.value.size());
  y /= static_cast<double>(scan.value.size());
  const double angle = std::atan2(y, x);
  const double alpha = params.alpha_degrees * M_PI / 180.0;
  const double wheel = params.velocity / 100.0 / wheel_radius;  // cm/s at the rim -> rad/s
  world::WheelSpeeds speeds;
  if (angle >= -alpha && angle <= alpha && std::hypot(x, y) < params.delta) {
    speeds.left = speeds.right = wheel;
  } else if (angle > 0) {
    speeds.left = wheel;
  } else {
    speeds.right = wheel;
  }
  return speeds;
}

// The 10-byte message every robot sends each tick: its index and the tick, little-endian, then padding.
inline world::RabBytes diffusion_message(std::size_t robot, std::uint32_t tick) {
  world::RabBytes bytes{};
  for (int b = 0; b < 4; ++b) bytes[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(robot >> (8 * b));
  for (int b = 0; b < 4; ++b) bytes[static_cast<std::size_t>(4 + b)] = static_cast<std::uint8_t>(tick >> (8 * b));
  bytes[8] = 0xd1;
  bytes[9] = 0xff;
  return bytes;
}

// A robot whose controller lists the `leds` actuator lights all 12 LEDs, one colour per robot (never black):
// the camera's worst case, every LED in range a blob.
inline world::LedColors diffusion_leds(std::size_t robot) {
  world::LedColors leds{};
  for (std::size_t c = 0; c < leds.size(); c += 3) {
    leds[c] = static_cast<std::uint8_t>(1 + robot % 255);
    leds[c + 1] = static_cast<std::uint8_t>(robot / 255 % 256);
    leds[c + 2] = 128;
  }
  return leds;
}

inline bool lists_leds(const scenario::Scenario& scenario, const scenario::RobotDef& robot) {
  const scenario::ControllerDef* controller = scenario.find_controller(robot.controller);
  if (controller == nullptr) return false;
  for (const std::string& actuator : controller->actuators) {
    if (actuator == "leds") return true;
  }
  return false;
}

// One control step of every live foot-bot from the readings of the current tick, set as the commands of the
// next step() (the timing contract of world.hpp).
inline void drive_diffusion(const DiffusionParams& params, world::World& world, double wheel_radius) {
  for (std::size_t i = 0; i < world.robot_count(); ++i) {
    if (world.robot(i).kind != scenario::RobotKind::FootBot || !world.alive(i)) continue;
    world::FootBotCommandIn command;
    command.wheels = diffusion_step(params, world.foot_bot_senses(i).proximity, wheel_radius);
    command.rab_data = diffusion_message(i, world.tick());
    if (lists_leds(world.scenario(), world.robot(i))) command.leds = diffusion_leds(i);
    world.set_command(i, command);
  }
}

}  // namespace swarm::bench
