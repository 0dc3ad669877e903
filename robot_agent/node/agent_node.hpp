#pragma once
// The DDS face of one robot's controller: readings in from rt/<id>/sensors, actions out on rt/<id>/cmd.
// Event-driven: the agent wakes once per readings sample and answers it with a command carrying the same
// tick. It takes time only from the readings, never from the wall clock, so a lockstep run is reproducible;
// the same loop serves a realtime world or a hardware bridge, which it cannot tell apart.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "robot_agent/control_interface/controller.hpp"

namespace swarm::agent {

struct AgentOptions {
  std::string robot_id;
  std::string controller;
  Params params;
  std::uint64_t seed = 0;        // the scenario seed; the controller gets one derived from (seed, robot id)
  int domain = 0;
  double tick_period = 0.1;      // s
  double world_timeout = 2.0;    // wall s of silence after which the agent reports the world lost
  // The run's token (docs/wire.md, "Whose readings an agent takes"): readings are taken only from writers whose
  // participant announces it. Without one, from the first writer heard from, until it is gone or silent for
  // world_timeout.
  std::optional<std::uint64_t> run_token;
  std::string report_path;       // if set, a JSON report of what the agent took and ignored, written at exit
};

// Exit code of an agent that found another, live agent driving its robot (docs/wire.md, "One agent per robot").
constexpr int kExitAnotherAgentOwnsRobot = 4;

// Seed of a robot's controller, from the scenario seed and the robot id (FNV-1a + splitmix64).
std::uint64_t robot_seed(std::uint64_t scenario_seed, const std::string& robot_id);

// Runs until `stop`. Returns a process exit code: 0 when stopped, kExitAnotherAgentOwnsRobot. Throws
// ParameterError for bad controller parameters.
int run_agent(const AgentOptions& options, const std::atomic<bool>& stop);

}  // namespace swarm::agent
