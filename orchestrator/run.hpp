#pragma once
// `swarm run`: one experiment end to end. Validates everything before any process starts, starts the world
// and one agent per robot, shows progress, stops everything at the end or on a signal (no orphans, no stale
// shared memory), and writes metrics.csv and summary.json beside the world's poses.csv (docs/output.md).
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace swarm::orchestrator {

struct RunOptions {
  std::string scenario_path;
  std::string out_dir = "out";
  std::optional<double> duration;     // simulated s, overrides the scenario's length
  std::optional<std::uint64_t> seed;
  std::optional<std::string> mode;    // lockstep | realtime
  std::optional<int> domain;          // DDS domain; default: SWARM_DOMAIN, else the first free one (domain_lock.hpp)
  std::string bin_dir;                // where swarm_world and swarm_agent are; default: beside this executable
  bool progress = true;
  // The launch deadline, wall s from the start of the first process: by then every process must be up, every
  // agent connected (the world's readings writer and command reader matched with it) and tick 0 answered, or
  // the run is stopped (exit 1) naming the robots that never connected. Default: default_launch_timeout. The
  // world gets the same value as its own --startup-timeout, a backstop for a world started by hand: it counts
  // from the world's own start, later, so this one ends a `swarm run` first.
  std::optional<double> launch_timeout;
  bool report = false;                // after the run, draw its plots (swarm report, report.hpp)
  // DDS discovery: "simple" (every participant announces itself to all, O(N^2)), "server" (the run starts a
  // Fast DDS discovery server, fast-discovery-server, and every process of the run is its client through
  // ROS_DISCOVERY_SERVER; the server only introduces participants that share a topic), or "auto": server above
  // kAutoDiscoveryServerRobots robots, where simple discovery's start-up storm starves a 2-core host.
  std::string discovery = "auto";
  // DDS transport of the run's processes (SWARM_TRANSPORT, idl/participant.hpp): "udp" (the default: no shared
  // memory, nothing an agent does can stall the world) or "datasharing" ("shm": faster, unsafe, opt-in).
  std::string transport = "udp";
};

constexpr std::size_t kAutoDiscoveryServerRobots = 16;

// 30 s, and 100 ms per robot for its process to start and discover the world. bench/RESULTS.md has start-ups
// of up to 45 s at 400 agents on a 2-core host: 50 ms per robot (50 s) would have left them 10 %.
inline double default_launch_timeout(std::size_t robots) { return 30.0 + 0.1 * static_cast<double>(robots); }

// The discovery scheme a run of `robots` robots uses for `requested` ("simple", "server" or "auto").
inline std::string effective_discovery(const std::string& requested, std::size_t robots) {
  if (requested != "auto") return requested;
  return robots > kAutoDiscoveryServerRobots ? "server" : "simple";
}

// The command line of robot's agent, as a run starts it (and as a test or a hardware set-up can start one by hand).
// With `run_token` (hex), the agent takes readings only from the world started with the same --run-token; without
// one, from the first writer it hears (docs/wire.md, "Whose readings an agent takes"). With `report_file`, it
// writes its report there as it exits (summary.json's readings_ignored).
std::vector<std::string> agent_argv(const scenario::Scenario& scenario, const scenario::RobotDef& robot,
                                    const std::string& bin_dir, int domain, const std::string& run_token = "",
                                    const std::string& report_file = "");

// A fresh random run token, as hex (wire::format_run_token).
std::string new_run_token();

// Returns the process exit code: 0 completed, 1 the run failed, 2 bad input (nothing was started),
// 130 interrupted.
int run_experiment(const RunOptions& options, const std::atomic<bool>& stop);

}  // namespace swarm::orchestrator
