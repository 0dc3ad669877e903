// swarm_world: the world server process. Normally started by `swarm run`; can be started by hand with the
// same scenario file the agents were configured from.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <optional>

#include "idl/participant.hpp"
#include "scenario/scenario.hpp"
#include "world/catalog.hpp"
#include "world/server/world_server.hpp"

namespace {
std::atomic<bool> stop_requested{false};
extern "C" void on_signal(int) { stop_requested = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_world: steps the ground physics, the eye-bot airframes, the sensors and the "
               "range-and-bearing medium, and serves them to one agent process per robot over DDS"};
  std::string scenario_path;
  std::string out_dir = ".";
  std::string mode;
  double duration = -1;
  long long seed = -1;
  int domain = swarm::wire::default_domain();
  double startup_timeout = 60;
  std::string log_level = "info";
  std::string run_token;
  bool list = false;
  bool fault_gate = false;
  app.add_flag("--list", list, "print the robot kinds, entities, sensors, actuators and media this world knows, "
                               "with their parameters and defaults, and exit");
  app.add_option("--scenario", scenario_path, "scenario file (.argos)");
  app.add_option("--out", out_dir, "output directory for poses.csv and world_result.json");
  app.add_option("--mode", mode, "lockstep or realtime (default: the scenario's)");
  app.add_option("--duration", duration, "simulated seconds (default: the scenario's length)");
  app.add_option("--seed", seed, "random seed (default: the scenario's)");
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--startup-timeout", startup_timeout, "wall seconds to wait for all agents");
  app.add_option("--run-token", run_token,
                 "hex token of the run, announced in discovery: agents given the same --run-token take readings "
                 "only from this world (docs/wire.md, \"Whose readings an agent takes\")");
  app.add_flag("--fault-gate", fault_gate,
               "lockstep: before each tick with scheduled faults due, wait until the orchestrator (swarm run) "
               "confirms it applied them (set by swarm run)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  CLI11_PARSE(app, argc, argv);
  if (list) {
    std::cout << swarm::world::list_known();
    return 0;
  }
  if (scenario_path.empty()) {
    std::cerr << "swarm_world: error: --scenario is required (or --list)\n";
    return 2;
  }
  std::optional<std::uint64_t> token;
  if (!run_token.empty()) {
    token = swarm::wire::parse_run_token(run_token);
    if (!token) {
      std::cerr << "swarm_world: error: --run-token '" << run_token << "' is not 1 to 16 hex digits\n";
      return 2;
    }
  }

  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [world] [%l] %v");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  try {
    swarm::scenario::LoadOptions load;
    if (seed >= 0) load.seed = static_cast<std::uint64_t>(seed);
    const swarm::scenario::Scenario scenario = swarm::scenario::load_scenario(scenario_path, load);
    swarm::world::ServerOptions options;
    options.domain = domain;
    options.out_dir = out_dir;
    options.startup_timeout = startup_timeout;
    if (token) options.participant_user_data = swarm::wire::world_user_data(*token);
    options.fault_gate = fault_gate;
    options.mode = scenario.cosim.mode;
    if (!mode.empty()) {
      auto parsed = swarm::scenario::time_mode_from_string(mode);
      if (!parsed) {
        std::cerr << "swarm_world: error: --mode '" << mode << "' (allowed: lockstep, realtime)\n";
        return 2;
      }
      options.mode = *parsed;
    }
    options.duration = duration >= 0 ? duration : scenario.experiment.length;
    return static_cast<int>(swarm::world::run_world_server(scenario, options, stop_requested));
  } catch (const std::exception& e) {
    std::cerr << "swarm_world: error: " << e.what() << "\n";
    return 2;
  }
}
