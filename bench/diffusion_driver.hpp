#pragma once
// The benchmark's in-process driver: the agents' footbot_diffusion controller law
// (robot_agent/controllers/footbot_diffusion.hpp, ARGoS's examples/controllers/footbot_diffusion), applied to
// every robot of a World between two steps. It stands in for the agent processes so that the benchmark measures
// the world alone (no DDS).
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/footbot_diffusion.hpp"
#include "scenario/scenario.hpp"
#include "world/world.hpp"

namespace swarm::bench {

using DiffusionParams = agent::DiffusionParams;

// The <params> of a footbot_diffusion controller, read and range-checked by the agent's own registry (the same
// defaults and limits `swarm_agent --list` shows).
inline DiffusionParams diffusion_params(const scenario::ControllerDef& def) {
  const agent::ControllerInfo* info = agent::find_controller("footbot_diffusion");
  if (info == nullptr) throw std::invalid_argument("footbot_diffusion is not a registered controller");
  return agent::diffusion_params(agent::resolve_params(*info, def.params));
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
    const world::ProximityScan& scan = world.foot_bot_senses(i).proximity;
    std::array<double, agent::kProximitySensors> value{}, angle{};
    for (std::size_t s = 0; s < agent::kProximitySensors; ++s) {
      value[s] = scan.value[s];
      angle[s] = scan.angle[s];
    }
    DiffusionParams robot = params;
    robot.wheel_radius = wheel_radius;  // the world's wheels
    const agent::DiffusionWheels wheels = agent::diffusion_wheels(robot, value, angle);
    world::FootBotCommandIn command;
    command.wheels.left = wheels.left;
    command.wheels.right = wheels.right;
    command.rab_data = agent::diffusion_message(static_cast<std::uint32_t>(i), world.tick());
    if (lists_leds(world.scenario(), world.robot(i))) command.leds = diffusion_leds(i);
    world.set_command(i, command);
  }
}

}  // namespace swarm::bench
