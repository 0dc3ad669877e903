#pragma once
// The DDS face of the world: publishes each robot's readings, collects each agent's commands, and holds the
// lockstep barrier — the one seam where external controllers plug into the step (MuJoCo's mj_step1/mj_step2).
//
//   lockstep: publish readings(k) -> wait for every responsive agent's command(k), up to the tick deadline
//             -> apply -> World::step() -> k+1.  Reruns with the same seed are bit-identical.
//             Scheduled faults (<cosimulation><faults>) happen at their tick: before a tick with faults due the
//             world waits at the fault gate until the orchestrator has applied them (fault_gate.hpp).
//   realtime: the world steps on the wall clock; whatever commands arrived by then are applied; late ones
//             are late and counted.
#include <atomic>
#include <string>

#include "scenario/scenario.hpp"

namespace swarm::world {

struct ServerOptions {
  int domain = 0;
  scenario::TimeMode mode = scenario::TimeMode::Lockstep;
  double duration = 0;           // simulated s; 0 = until stopped
  std::string out_dir = ".";     // poses.csv and world_result.json go here
  double startup_timeout = 60;   // wall s to wait for every agent to connect
  double status_period = 0.25;   // wall s between WorldStatus samples
  std::string participant_user_data;  // announced in discovery: the run's token (wire::world_user_data)
  // Lockstep: stop at the fault gate (fault_gate.hpp) of every tick with scheduled faults due, until the
  // orchestrator confirms it applied them. `swarm run` sets it; a world started by hand has nobody to apply them.
  bool fault_gate = false;
  double fault_gate_timeout = 10;  // wall s to wait for that confirmation before the run fails
};

enum class ServerExit : int { Completed = 0, Error = 1, AgentsMissing = 3, Interrupted = 130 };

// Runs the experiment until `duration` or until `stop` becomes true. Writes out_dir/poses.csv and
// out_dir/world_result.json in every case where the run started.
ServerExit run_world_server(const scenario::Scenario& scenario, const ServerOptions& options,
                            const std::atomic<bool>& stop);

}  // namespace swarm::world
