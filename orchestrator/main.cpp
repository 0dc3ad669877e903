// swarm: the orchestrator's command line. `swarm run SCENARIO [--out DIR] [--duration S] [--seed N]
// [--mode lockstep|realtime]` is the public contract (docs/cli.md); scripts depend on it.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>

#include "orchestrator/control.hpp"
#include "orchestrator/report.hpp"
#include "orchestrator/run.hpp"

namespace {
std::atomic<bool> stop_requested{false};
extern "C" void on_signal(int) { stop_requested = true; }

// `swarm status` as a table.
void print_status(const nlohmann::json& status) {
  if (status.contains("tick")) {
    std::printf("tick %u  t=%.1f s  x%.1f real time  alive %u/%zu\n", status["tick"].get<unsigned>(),
                status["time"].get<double>(), status["real_time_factor"].get<double>(),
                status["alive"].get<unsigned>(), status["robots"].size());
  }
  std::printf("%-16s %-9s %8s %-8s %-6s %10s %10s %8s %9s %9s\n", "robot", "kind", "pid", "process", "alive",
              "last_tick", "cmds_in", "missed", "rejected", "restarts");
  for (const auto& r : status["robots"]) {
    const bool known = r.contains("alive");
    std::printf("%-16s %-9s %8d %-8s %-6s %10s %10s %8s %9s %9d\n", r["robot"].get<std::string>().c_str(),
                r["kind"].get<std::string>().c_str(), r["pid"].get<int>(), r["process"].get<std::string>().c_str(),
                known ? (r["alive"].get<bool>() ? "yes" : "no") : "?",
                known ? std::to_string(r["last_command_tick"].get<unsigned>()).c_str() : "-",
                known ? std::to_string(r["commands_received"].get<unsigned>()).c_str() : "-",
                known ? std::to_string(r["commands_missed"].get<unsigned>()).c_str() : "-",
                known ? std::to_string(r["commands_rejected"].get<unsigned>()).c_str() : "-",
                r["restarts"].get<int>());
  }
}

int control(std::optional<pid_t> run, const std::string& request, bool json = false) {
  try {
    const nlohmann::json response = swarm::orchestrator::send_control(run, request);
    if (!response.value("ok", false)) {
      std::cerr << "swarm: error: " << response.value("message", std::string("refused")) << "\n";
      return 1;
    }
    if (json) {
      std::cout << response.dump() << "\n";
    } else if (request == "status") {
      print_status(response);
    } else {
      std::cout << response.value("message", std::string()) << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "swarm: error: " << e.what() << "\n";
    return 1;
  }
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm: runs robot-swarm experiments with one process per robot over DDS"};
  app.require_subcommand(1);

  swarm::orchestrator::RunOptions run;
  double duration = 0;
  long long seed = -1;
  std::string mode;
  int domain = -1;
  bool quiet = false;
  CLI::App* run_cmd = app.add_subcommand("run", "run one experiment end to end");
  run_cmd->add_option("scenario", run.scenario_path, "scenario file (.argos)")->required();
  run_cmd->add_option("--out", run.out_dir, "output directory (poses.csv, summary.json, logs/)");
  auto* duration_opt = run_cmd->add_option("--duration", duration, "simulated seconds (default: the scenario's length)");
  auto* seed_opt = run_cmd->add_option("--seed", seed, "random seed (default: the scenario's)");
  auto* mode_opt = run_cmd->add_option("--mode", mode, "lockstep or realtime (default: the scenario's)");
  auto* domain_opt = run_cmd->add_option("--domain", domain, "DDS domain id, 0..232 (default: SWARM_DOMAIN, else the first free one of 10..209); "
                                       "refused (exit 2) if another run on this host holds it");
  double launch_timeout = 0;
  auto* launch_opt = run_cmd->add_option(
      "--launch-timeout,--startup-timeout", launch_timeout,
      "wall seconds for the run to start: every process up, every agent connected to the world and tick 0 "
      "answered; past it everything is stopped, exit 1, naming the robots that never connected (default: 30 + "
      "0.1 per robot; --startup-timeout is its old name)");
  run_cmd->add_option("--bin-dir", run.bin_dir, "directory of swarm_world and swarm_agent");
  run_cmd->add_option("--discovery", run.discovery,
                      "DDS discovery: simple, server (a Fast DDS discovery server) or auto (server above 16 robots)")
      ->check(CLI::IsMember({"simple", "server", "auto"}));
  run_cmd->add_option("--transport", run.transport,
                      "DDS transport of every process: udp (default: UDPv4 only, no shared memory, so no agent "
                      "can stall or abort the world) or datasharing (UNSAFE, opt-in: readings and commands through "
                      "Fast DDS data-sharing segments, faster, but an agent frozen for over 1 s inside one of their "
                      "locks aborts the world; 'shm' is its old name)")
      ->check(CLI::IsMember({"udp", "datasharing", "shm"}));
  run_cmd->add_flag("--quiet", quiet, "no progress line");
  run_cmd->add_flag("--report", run.report, "after the run, draw its plots as `swarm report DIR` does");

  std::string report_dir;
  CLI::App* report_cmd = app.add_subcommand(
      "report", "draw a run's plots (trajectories.png, formation_error.png, altitude.png) with /usr/bin/python3");
  report_cmd->add_option("dir", report_dir, "output directory of a `swarm run`")->required();

  // Control of a running `swarm run`, from another shell.
  int run_pid = -1;
  std::string robot;
  CLI::App* status_cmd = app.add_subcommand("status", "robots, pids, liveness, last tick, messages of a running run");
  status_cmd->add_option("--run", run_pid, "orchestrator pid of the run (default: the only run)");
  bool status_json = false;
  status_cmd->add_flag("--json", status_json, "print the status as one JSON object");
  std::vector<std::pair<std::string, CLI::App*>> actions;
  for (const auto& [name, help] : std::vector<std::pair<std::string, std::string>>{
           {"kill", "SIGKILL a robot's agent (a crash)"},
           {"stop", "SIGSTOP a robot's agent (a frozen robot)"},
           {"cont", "SIGCONT a stopped agent"},
           {"restart", "restart a robot's agent process"}}) {
    CLI::App* cmd = app.add_subcommand(name, help);
    cmd->add_option("robot", robot, "robot id, e.g. fb1")->required();
    cmd->add_option("--run", run_pid, "orchestrator pid of the run (default: the only run)");
    actions.emplace_back(name, cmd);
  }
  CLI11_PARSE(app, argc, argv);
  const std::optional<pid_t> run_selector = run_pid > 0 ? std::optional<pid_t>(run_pid) : std::nullopt;
  if (report_cmd->parsed()) return swarm::orchestrator::make_report(report_dir);
  if (status_cmd->parsed()) return control(run_selector, "status", status_json);
  for (const auto& [name, cmd] : actions) {
    if (cmd->parsed()) return control(run_selector, name + " " + robot);
  }

  spdlog::set_pattern("[%H:%M:%S.%e] [swarm] [%l] %v");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);

  if (run_cmd->parsed()) {
    if (duration_opt->count()) run.duration = duration;
    if (seed_opt->count()) {
      if (seed < 0) {
        std::cerr << "swarm: error: --seed must be >= 0\n";
        return 2;
      }
      run.seed = static_cast<std::uint64_t>(seed);
    }
    if (mode_opt->count()) run.mode = mode;
    if (domain_opt->count()) run.domain = domain;
    if (launch_opt->count()) run.launch_timeout = launch_timeout;
    run.progress = !quiet;
    return swarm::orchestrator::run_experiment(run, stop_requested);
  }
  return 2;
}
