// swarm_agent: one robot's onboard software as its own process. It subscribes to its robot's readings and
// publishes its commands; whether a world server or a hardware bridge answers, it cannot tell.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <iostream>

#include "idl/participant.hpp"
#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/node/agent_node.hpp"

namespace {
std::atomic<bool> stop_requested{false};
extern "C" void on_signal(int) { stop_requested = true; }

void list_controllers() {
  for (const auto& info : swarm::agent::controller_registry()) {
    std::cout << info.name << " (" << (info.kind == swarm::agent::Kind::FootBot ? "foot-bot" : "eye-bot")
              << "): " << info.description << "\n";
    for (const auto& p : info.params) {
      std::cout << "    " << p.name << " = " << p.default_value << "  [" << p.min << ", " << p.max << "]  "
                << p.doc << "\n";
    }
  }
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_agent: runs one robot's controller against its DDS sensor and command topics"};
  app.footer("Exit codes: 0 stopped by SIGTERM/SIGINT; 2 bad input; 4 another agent owns the robot (one agent per "
             "robot: the world applies the commands of the first one, and the others exit).");
  swarm::agent::AgentOptions options;
  options.domain = swarm::wire::default_domain();
  std::vector<std::string> params;
  bool list = false;
  std::string log_level = "info";
  std::string run_token;
  app.add_flag("--list", list, "list the controllers this binary knows, with their parameters");
  app.add_option("--id", options.robot_id, "robot id, e.g. fb0 (topics rt/<id>/sensors and rt/<id>/cmd)");
  app.add_option("--controller", options.controller, "controller name (see --list)");
  app.add_option("--param", params, "controller parameter name=value (repeatable)");
  app.add_option("--seed", options.seed, "scenario seed");
  app.add_option("--domain", options.domain, "DDS domain id");
  app.add_option("--tick-period", options.tick_period, "seconds per tick")->check(CLI::PositiveNumber);
  app.add_option("--world-timeout", options.world_timeout, "seconds of silence before the world counts as lost");
  app.add_option("--run-token", run_token,
                 "hex token of the run: take readings only from writers whose participant announces it (the world "
                 "given the same --run-token). Without it: from the first writer heard from, until it is gone or "
                 "silent for --world-timeout");
  app.add_option("--report", options.report_path,
                 "write a JSON report at exit: commands answered, readings taken and ignored by reason");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  CLI11_PARSE(app, argc, argv);

  if (list) {
    list_controllers();
    return 0;
  }
  if (options.robot_id.empty() || options.controller.empty()) {
    std::cerr << "swarm_agent: error: --id and --controller are required (or --list)\n";
    return 2;
  }
  if (!run_token.empty()) {
    options.run_token = swarm::wire::parse_run_token(run_token);
    if (!options.run_token) {
      std::cerr << "swarm_agent: error: --run-token '" << run_token << "' is not 1 to 16 hex digits\n";
      return 2;
    }
  }
  for (const auto& p : params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "swarm_agent: error: --param '" << p << "' is not name=value\n";
      return 2;
    }
    options.params[p.substr(0, eq)] = p.substr(eq + 1);
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [agent " + options.robot_id + "] [%l] %v");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    return swarm::agent::run_agent(options, stop_requested);
  } catch (const std::exception& e) {
    std::cerr << "swarm_agent: error: " << e.what() << "\n";
    return 2;
  }
}
