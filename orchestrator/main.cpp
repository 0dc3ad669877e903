// swarm: the orchestrator's command line. `swarm run SCENARIO [--out DIR] [--duration S] [--seed N]
// [--mode lockstep|realtime]` is the public contract (docs/cli.md); scripts depend on it.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>

#include "orchestrator/run.hpp"

namespace {
std::atomic<bool> stop_requested{false};
extern "C" void on_signal(int) { stop_requested = true; }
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
  auto* domain_opt = run_cmd->add_option("--domain", domain, "DDS domain id (default: SWARM_DOMAIN or from the pid)");
  run_cmd->add_option("--startup-timeout", run.startup_timeout, "wall seconds for every agent to connect");
  run_cmd->add_option("--bin-dir", run.bin_dir, "directory of swarm_world and swarm_agent");
  run_cmd->add_flag("--quiet", quiet, "no progress line");
  CLI11_PARSE(app, argc, argv);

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
    run.progress = !quiet;
    return swarm::orchestrator::run_experiment(run, stop_requested);
  }
  return 2;
}
