#include "orchestrator/run.hpp"

#include <spdlog/spdlog.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>
#include <poll.h>
#include <unistd.h>

#include <csignal>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <random>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/shm_cleanup.hpp"
#include "idl/topics.hpp"
#include "orchestrator/control.hpp"
#include "orchestrator/domain_lock.hpp"
#include "orchestrator/process.hpp"
#include "orchestrator/report.hpp"
#include "orchestrator/startup.hpp"
#include "orchestrator/supervisor.hpp"
#include "orchestrator/summary.hpp"
#include "orchestrator/timeline.hpp"
#include "orchestrator/trajectory.hpp"
#include "robot_agent/control_interface/controller.hpp"
#include "scenario/scenario.hpp"

namespace swarm::orchestrator {
namespace {

namespace fs = std::filesystem;
namespace msg = swarm_msgs::msg;
using Clock = std::chrono::steady_clock;

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Every robot's controller exists, drives the robot's kind, accepts its parameters, and can drive that robot
// (ControllerInfo::check_robot: a constraint the agent would otherwise only find at start-up, and exit on).
void validate_controllers(const scenario::Scenario& s) {
  std::string refused;         // the first robot a controller cannot drive, as the error line
  std::size_t more_refused = 0;
  for (std::size_t position = 0; position < s.robots.size(); ++position) {
    const scenario::RobotDef& robot = s.robots[position];
    const scenario::ControllerDef* def = s.find_controller(robot.controller);
    if (def == nullptr) throw BadInput(s.file + ": robot '" + robot.id + "': no controller '" + robot.controller + "'");
    const agent::ControllerInfo* info = agent::find_controller(def->name);
    if (info == nullptr) {
      std::string known;
      for (const auto& c : agent::controller_registry()) known += (known.empty() ? "" : ", ") + c.name;
      throw BadInput(s.file + ": controller '" + def->id + "': unknown controller '" + def->name +
                     "' (known: " + known + ")");
    }
    const bool foot_bot = robot.kind == scenario::RobotKind::FootBot;
    if (foot_bot != (info->kind == agent::Kind::FootBot)) {
      throw BadInput(s.file + ": robot '" + robot.id + "' is a " + scenario::to_string(robot.kind) +
                     " but controller '" + def->name + "' drives " + (foot_bot ? "eye-bots" : "foot-bots"));
    }
    agent::RobotPlan plan;
    try {
      plan.params = agent::resolve_params(*info, def->params);
    } catch (const agent::ParameterError& e) {
      throw BadInput(s.file + ": controller '" + def->id + "': " + e.what());
    }
    plan.robot_id = robot.id;
    plan.position = position;
    plan.robot_count = s.robots.size();
    try {
      agent::check_robot(*info, plan);
    } catch (const agent::ParameterError& e) {
      if (refused.empty()) {
        refused = s.file + ": robot '" + robot.id + "': controller '" + def->name + "' cannot drive it: " + e.what();
      } else {
        ++more_refused;
      }
    }
  }
  // One line still, but a 1,000-robot scenario learns how many robots are refused, not only the first.
  if (more_refused > 0) refused += " (and " + std::to_string(more_refused) + " more robots)";
  if (!refused.empty()) throw BadInput(refused);
}

// The run's DDS domain, held until the run ends (domain_lock.hpp): --domain, else SWARM_DOMAIN, else the first
// free one of kFirstRunDomain..kLastRunDomain. A given domain another run holds is refused, not shared: two runs
// in one domain would hear each other's robots.
DomainLock pick_domain(const RunOptions& options) {
  std::optional<int> given = options.domain;
  std::string source = "--domain";
  if (!given) {
    if (const char* env = std::getenv("SWARM_DOMAIN")) {
      source = "SWARM_DOMAIN";
      char* end = nullptr;
      errno = 0;
      const long value = std::strtol(env, &end, 10);
      if (*env == '\0' || *end != '\0' || errno != 0 || value < 0 || value > kMaxDomain) {
        throw BadInput("SWARM_DOMAIN '" + std::string(env) + "' is not a DDS domain id (0.." +
                       std::to_string(kMaxDomain) + ")");
      }
      given = static_cast<int>(value);
    }
  }
  try {
    if (!given) return DomainLock::first_free(kDomainLockDir, kFirstRunDomain, kLastRunDomain);
    if (*given < 0 || *given > kMaxDomain) {
      throw BadInput(source + " " + std::to_string(*given) + " is not a DDS domain id (0.." +
                     std::to_string(kMaxDomain) + ")");
    }
    return DomainLock::exactly(kDomainLockDir, *given);
  } catch (const DomainUnavailable& e) {
    throw BadInput(given ? source + " " + std::to_string(*given) + ": " + e.what() +
                               "; give another, or none for a free one"
                         : std::string(e.what()));
  }
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The latest WorldStatus, for the progress line, and apart from it the latest start-up status (tick 0, not
// finished: who has connected, world_server.cpp's wait_for_agents), so that nothing that acts on a running
// world's statuses (scheduled faults, `swarm status`) mistakes start-up for the run's first tick.
class StatusWatcher {
 public:
  explicit StatusWatcher(int domain)
      : participant_(wire::ParticipantOptions{domain, "swarm_orchestrator", true}),
        reader_(participant_, wire::world_status_topic(), wire::status_reader_qos(),
                [this](const msg::WorldStatus& status) {
                  std::lock_guard<std::mutex> lock(mutex_);
                  if (status.tick() == 0 && !status.finished()) {
                    startup_ = status;
                    has_startup_ = true;
                    return;
                  }
                  latest_ = status;
                  has_ = true;
                }) {}

  bool latest(msg::WorldStatus& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!has_) return false;
    out = latest_;
    return true;
  }

  bool startup(msg::WorldStatus& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!has_startup_) return false;
    out = startup_;
    return true;
  }

 private:
  wire::Participant participant_;
  std::mutex mutex_;
  msg::WorldStatus latest_;
  bool has_ = false;
  msg::WorldStatus startup_;
  bool has_startup_ = false;
  wire::Reader<msg::WorldStatus, msg::WorldStatusPubSubType> reader_;
};

// What the processes of a run are doing before it starts (tick 0 answered by every agent), and the one line
// that ends the run when they cannot start it: a process that exited, or the launch deadline.
class StartupWatch {
 public:
  StartupWatch(ProcessGroup& processes, std::size_t world_index, const scenario::Scenario& scenario,
               StatusWatcher& status, FaultGateServer* fault_gate, std::string out_dir, Clock::time_point started,
               double launch_timeout)
      : processes_(processes),
        world_index_(world_index),
        scenario_(scenario),
        status_(status),
        fault_gate_(fault_gate),
        out_dir_(std::move(out_dir)),
        started_(started),
        launch_timeout_(launch_timeout),
        deadline_(started + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(launch_timeout))) {}

  // The run has started: the world reported a tick past 0 (or finished), stopped at a fault gate (tick 0's
  // scheduled faults are the watch loop's to apply), or completed and exited.
  bool started() {
    msg::WorldStatus s;
    if (status_.latest(s)) return true;
    if (fault_gate_ != nullptr && fault_gate_->world_has_gated()) return true;
    const Child& world = processes_.child(world_index_);
    return world.exit && !world.exit->signaled && world.exit->code == 0;
  }

  // Why the start-up failed, or "" while it may still succeed. Reaps the run's processes: none of them may exit
  // before the run has started (no fault is injected before tick 0, the control channel refuses them).
  std::string failure() {
    processes_.poll();
    if (started()) return "";
    std::string first;
    std::size_t others = 0;
    for (std::size_t i = 0; i < processes_.size(); ++i) {
      const Child& c = processes_.child(i);
      if (!c.exit) continue;
      if (!first.empty()) {
        ++others;
        continue;
      }
      first = exit_before_start(c.name, *c.exit, c.log_path);
    }
    if (!first.empty()) {
      if (others > 0) first += "; " + std::to_string(others) + " more processes exited meanwhile";
      return first;
    }
    if (Clock::now() < deadline_) return "";
    return deadline_message();
  }

  // The progress line while starting.
  std::string progress() {
    const auto wall = std::chrono::duration_cast<std::chrono::seconds>(Clock::now() - started_).count();
    msg::WorldStatus s;
    std::ostringstream line;
    if (!status_.startup(s)) {
      line << "starting " << scenario_.robots.size() << " agents + world (" << wall << " s)";
    } else if (s.alive() < s.robots()) {
      line << "starting: " << s.alive() << "/" << s.robots() << " agents connected (" << wall << " s)";
    } else {
      line << "starting: all " << s.robots() << " agents connected, waiting for tick 0 (" << wall << " s)";
    }
    return line.str();
  }

 private:
  std::string deadline_message() {
    std::vector<std::string> robots;
    for (const auto& robot : scenario_.robots) robots.push_back(robot.id);
    msg::WorldStatus s;
    const bool known = status_.startup(s);
    return launch_deadline_message(launch_timeout_, robots, known ? &s : nullptr, out_dir_);
  }

  ProcessGroup& processes_;
  std::size_t world_index_;
  const scenario::Scenario& scenario_;
  StatusWatcher& status_;
  FaultGateServer* fault_gate_;  // null: no scheduled faults in lockstep
  std::string out_dir_;
  Clock::time_point started_;
  double launch_timeout_;
  Clock::time_point deadline_;
};

// The first executable called `name` on PATH, or "" if there is none.
std::string find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return "";
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return nlohmann::json::object();
  }
}

// Stops every process of the run and removes what the ones that did not exit cleanly left in /dev/shm; returns
// how many files that was.
std::size_t stop_and_clean(ProcessGroup& processes) {
  processes.stop_all(std::chrono::milliseconds(3000));
  const wire::ShmCleanupReport cleanup = wire::clean_stale_shm(processes.unclean_exit_pids());
  const wire::ShmCleanupReport orphans = wire::remove_orphan_ports();
  const std::size_t removed = cleanup.removed.size() + orphans.removed.size();
  if (removed > 0) {
    spdlog::info("removed {} stale shared-memory files left by processes that did not exit cleanly", removed);
  }
  return removed;
}

}  // namespace

std::string new_run_token() {
  std::random_device entropy;
  const std::uint64_t token = (static_cast<std::uint64_t>(entropy()) << 32) ^ entropy();
  return wire::format_run_token(token);
}

std::vector<std::string> agent_argv(const scenario::Scenario& scenario, const scenario::RobotDef& robot,
                                    const std::string& bin_dir, int domain, const std::string& run_token,
                                    const std::string& report_file) {
  const scenario::ControllerDef* def = scenario.find_controller(robot.controller);
  if (def == nullptr) throw std::invalid_argument("robot " + robot.id + " has no controller definition");
  std::vector<std::string> argv = {bin_dir + "/swarm_agent", "--id", robot.id, "--controller", def->name,
                                   "--seed", std::to_string(scenario.experiment.random_seed),
                                   "--domain", std::to_string(domain),
                                   "--tick-period", format_number(1.0 / scenario.experiment.ticks_per_second)};
  for (const auto& [name, value] : def->params) {
    argv.push_back("--param");
    argv.push_back(name + "=" + value);
  }
  if (!run_token.empty()) argv.insert(argv.end(), {"--run-token", run_token});
  if (!report_file.empty()) argv.insert(argv.end(), {"--report", report_file});
  return argv;
}

int run_experiment(const RunOptions& options, const std::atomic<bool>& stop) {
  // ---- everything is checked before any process starts ----------------------------------------------------
  scenario::Scenario scenario;
  double duration = 0;
  try {
    if (options.mode && !scenario::time_mode_from_string(*options.mode)) {
      throw BadInput("--mode '" + *options.mode + "' (allowed: lockstep, realtime)");
    }
    if (options.duration && !(std::isfinite(*options.duration) && *options.duration > 0)) {
      throw BadInput("--duration must be a positive number of seconds");
    }
    if (options.launch_timeout && !(std::isfinite(*options.launch_timeout) && *options.launch_timeout > 0)) {
      throw BadInput("--launch-timeout must be a positive number of seconds");
    }
    scenario::LoadOptions load;
    load.seed = options.seed;
    scenario = scenario::load_scenario(options.scenario_path, load);
    validate_controllers(scenario);
    duration = options.duration ? *options.duration : scenario.experiment.length;
  } catch (const std::exception& e) {
    std::cerr << "swarm: error: " << e.what() << "\n";
    return 2;
  }
  const std::string bin_dir = options.bin_dir.empty() ? executable_dir() : options.bin_dir;
  for (const char* exe : {"swarm_world", "swarm_agent"}) {
    if (::access((bin_dir + "/" + exe).c_str(), X_OK) != 0) {
      std::cerr << "swarm: error: " << bin_dir << "/" << exe << " not found or not executable\n";
      return 2;
    }
  }
  std::string discovery_server;
  const std::string discovery = effective_discovery(options.discovery, scenario.robots.size());
  if (discovery == "server") {
    discovery_server = find_in_path("fast-discovery-server");
    if (discovery_server.empty()) {
      std::cerr << "swarm: error: --discovery server needs fast-discovery-server on PATH (Debian: fastdds-tools)\n";
      return 2;
    }
  } else if (discovery != "simple") {
    std::cerr << "swarm: error: --discovery '" << options.discovery << "' (allowed: simple, server)\n";
    return 2;
  }
  // Taken before anything in the output directory changes: a refused run leaves the previous one's files.
  std::optional<DomainLock> domain_lock;
  try {
    domain_lock = pick_domain(options);
  } catch (const std::exception& e) {
    std::cerr << "swarm: error: " << e.what() << "\n";
    return 2;
  }
  const int domain = domain_lock->domain();
  std::error_code ec;
  fs::create_directories(options.out_dir + "/logs", ec);
  if (!ec) fs::create_directories(options.out_dir + "/agents", ec);  // the agents' reports
  if (ec) {
    std::cerr << "swarm: error: cannot create " << options.out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  fs::remove(options.out_dir + "/poses.csv", ec);
  fs::remove(options.out_dir + "/world_result.json", ec);
  fs::remove(options.out_dir + "/summary.json", ec);
  fs::remove(options.out_dir + "/metrics.csv", ec);

  const double launch_timeout =
      options.launch_timeout ? *options.launch_timeout : default_launch_timeout(scenario.robots.size());
  const std::string mode = options.mode ? *options.mode : scenario::to_string(scenario.cosim.mode);
  const std::uint64_t seed = scenario.experiment.random_seed;
  // The world announces it, and the run's agents take readings only from writers that do (docs/wire.md).
  const std::string run_token = new_run_token();
  const std::string scenario_path = fs::absolute(options.scenario_path).string();
  spdlog::info("{}: {} robots, {} mode, {} s, seed {}, DDS domain {}", options.scenario_path,
               scenario.robots.size(), mode, duration, seed, domain);

  const std::optional<wire::Transport> transport = wire::transport_from_string(options.transport);
  if (!transport) {
    std::cerr << "swarm: error: --transport '" << options.transport << "' (allowed: udp, datasharing)\n";
    return 2;
  }
  // Set even for the default, so that a SWARM_TRANSPORT in the user's shell cannot give the run's processes
  // another transport than the one summary.json reports; inherited by the world and every agent.
  ::setenv("SWARM_TRANSPORT", wire::to_string(*transport), 1);
  if (*transport == wire::Transport::DataSharing) {
    spdlog::warn("--transport datasharing: an agent frozen for over 1 s inside a Fast DDS data-sharing lock aborts "
                 "the world (docs/robustness.md)");
  }
  ProcessGroup processes;
  if (!discovery_server.empty()) {
    // One server per run, on a port of the run's own (domains differ between concurrent runs). Started first
    // and in the orchestrator's environment, so that every participant of the run, the orchestrator's own
    // included, is its client; clients retry until it answers.
    const int port = 11811 + domain;
    try {
      // Stopped with SIGINT, the signal it shuts down cleanly on (on SIGTERM it dies and leaves its own
      // segments, and every client's port it had opened, in /dev/shm), and last, once no client needs it.
      processes.start("discovery", {discovery_server, "-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)},
                      options.out_dir + "/logs/discovery.log", StopPolicy{SIGINT, true});
    } catch (const std::exception& e) {
      std::cerr << "swarm: error: " << e.what() << "\n";
      return 1;
    }
    ::setenv("ROS_DISCOVERY_SERVER", ("127.0.0.1:" + std::to_string(port)).c_str(), 1);
    spdlog::info("discovery server on 127.0.0.1:{}", port);
  }
  StatusWatcher status(domain);
  const auto started = Clock::now();
  std::size_t world_index = 0;
  AgentTable agents;
  try {
    world_index = processes.start(
        "world",
        {bin_dir + "/swarm_world", "--scenario", scenario_path, "--out", options.out_dir, "--mode", mode,
         "--duration", format_number(duration), "--seed", std::to_string(seed), "--domain", std::to_string(domain),
         "--startup-timeout", format_number(launch_timeout), "--run-token", run_token, "--fault-gate"},
        options.out_dir + "/logs/world.log");
    for (const auto& robot : scenario.robots) {
      AgentEntry entry;
      entry.robot = robot.id;
      entry.kind = scenario::to_string(robot.kind);
      entry.argv = agent_argv(scenario, robot, bin_dir, domain, run_token,
                              options.out_dir + "/agents/" + robot.id + ".json");
      entry.child = processes.start(robot.id, entry.argv, options.out_dir + "/logs/" + robot.id + ".log");
      agents.push_back(std::move(entry));
    }
  } catch (const std::exception& e) {
    std::cerr << "swarm: error: " << e.what() << "\n";
    processes.stop_all(std::chrono::milliseconds(2000));
    return 1;
  }
  std::unique_ptr<ControlServer> control;
  try {
    control = std::make_unique<ControlServer>(nlohmann::json{
        {"out", fs::absolute(options.out_dir).string()}, {"scenario", scenario_path}, {"domain", domain}});
  } catch (const std::exception& e) {
    spdlog::warn("no control channel ({}); swarm kill/stop/restart/status will not reach this run", e.what());
  }
  Supervisor supervisor(processes, agents, options.out_dir, started);
  // Lockstep: scheduled faults happen at their tick, when the world stops at its fault gate and asks for them
  // (supervisor.hpp FaultGateServer); a lockstep world runs far faster than real time and would not wait for the
  // status-driven firing below. The world learns of the gate from --fault-gate above, and its transient-local
  // request reaches this reader whenever it matches.
  std::unique_ptr<FaultGateServer> fault_gate;
  if (scenario::time_mode_from_string(mode) == scenario::TimeMode::Lockstep && !scenario.faults.empty()) {
    try {
      fault_gate = std::make_unique<FaultGateServer>(domain, scenario);
    } catch (const std::exception& e) {
      std::cerr << "swarm: error: " << e.what() << "\n";
      stop_and_clean(processes);
      return 1;
    }
  }

  // ---- start-up: until every agent has answered tick 0 ------------------------------------------------------
  {
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    StartupWatch watch(processes, world_index, scenario, status, fault_gate.get(), options.out_dir, started,
                       launch_timeout);
    auto next_progress = Clock::now();
    bool drawn = false;  // a progress line is on the terminal
    // Ctrl-C here is the watch loop's to handle, as during the run.
    while (!stop) {
      const std::string failure = watch.failure();
      if (!failure.empty()) {
        if (drawn && tty) std::cerr << "\n";
        control.reset();
        stop_and_clean(processes);
        std::cerr << "swarm: error: " << failure << "\n";
        return 1;
      }
      if (watch.started()) break;
      if (control) {
        while (auto request = control->accept_request()) {
          // A fault before tick 0 would read as a start-up failure; the run takes them once it has started.
          control->reply(request->rfind("status", 0) == 0
                             ? supervisor.handle(*request)
                             : nlohmann::json{{"ok", false},
                                              {"message", "the run has not started yet (tick 0); try again once "
                                                          "it has"}});
        }
      }
      if (options.progress && Clock::now() >= next_progress) {
        std::cerr << (tty ? "\r\033[K" : "") << watch.progress() << (tty ? "" : "\n") << std::flush;
        drawn = true;
        next_progress = Clock::now() + (tty ? std::chrono::milliseconds(250) : std::chrono::seconds(2));
      }
      if (control) {
        pollfd p{control->fd(), POLLIN, 0};
        ::poll(&p, 1, 20);  // wakes at once for a control request; otherwise paces the loop
      }
      processes.wait(world_index, std::chrono::milliseconds(control ? 0 : 20));
    }
  }

  // ---- watch ---------------------------------------------------------------------------------------------
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const std::uint64_t total_ticks =
      static_cast<std::uint64_t>(std::llround(duration * scenario.experiment.ticks_per_second));
  auto next_progress = Clock::now();
  bool interrupted = false;
  std::size_t next_fault = 0;
  while (processes.child(world_index).running()) {
    if (stop && !interrupted) {
      interrupted = true;
      if (options.progress) std::cerr << (tty ? "\n" : "") << "swarm: stopping\n";
      processes.signal(world_index, SIGTERM);  // the world writes what it has, then exits
    }
    supervisor.reap();
    msg::WorldStatus s;
    const bool have_status = status.latest(s);
    if (have_status) supervisor.observe(s);
    // Realtime: scheduled faults fire when the world reports their simulated time. Lockstep: at the world's gate.
    if (fault_gate) fault_gate->serve(supervisor);
    while (!fault_gate && have_status && next_fault < scenario.faults.size() &&
           scenario.faults[next_fault].time <= s.time()) {
      const scenario::FaultDef& fault = scenario.faults[next_fault++];
      supervisor.apply(scenario::to_string(fault.action), fault.robot, fault.chaos ? "chaos" : "schedule");
    }
    if (control) {
      while (auto request = control->accept_request()) control->reply(supervisor.handle(*request));
    }
    if (options.progress && Clock::now() >= next_progress) {
      std::ostringstream line;
      if (have_status) {
        line << "tick " << s.tick();
        if (total_ticks) line << "/" << total_ticks;
        line << "  t=" << std::fixed;
        line.precision(1);
        line << s.time() << " s  x" << s.real_time_factor() << " real time  alive " << s.alive() << "/"
             << s.robots() << "  missed " << s.missed_commands();
      } else {
        line << "starting " << scenario.robots.size() << " agents + world ("
             << std::chrono::duration_cast<std::chrono::seconds>(Clock::now() - started).count() << " s)";
      }
      if (tty) {
        std::cerr << "\r\033[K" << line.str() << std::flush;
      } else {
        std::cerr << line.str() << "\n";
      }
      next_progress = Clock::now() + (tty ? std::chrono::milliseconds(250) : std::chrono::seconds(2));
    }
    // Wakes at once for a control request or a fault gate; otherwise paces the loop.
    std::vector<pollfd> wake;
    if (control) wake.push_back({control->fd(), POLLIN, 0});
    if (fault_gate) wake.push_back({fault_gate->fd(), POLLIN, 0});
    if (!wake.empty()) ::poll(wake.data(), wake.size(), 20);
    processes.wait(world_index, std::chrono::milliseconds(wake.empty() ? 20 : 0));
  }
  if (options.progress && tty) std::cerr << "\n";
  control.reset();  // no control requests once the run is over
  fault_gate.reset();

  // ---- stop everything, leave nothing behind --------------------------------------------------------------
  const std::size_t stale_shm_removed = stop_and_clean(processes);

  const ChildExit world_exit = *processes.child(world_index).exit;
  nlohmann::json process_list = nlohmann::json::array();
  for (std::size_t i = 0; i < processes.size(); ++i) {
    const Child& c = processes.child(i);
    process_list.push_back({{"name", c.name},
                            {"pid", c.pid},
                            {"exit", c.exit ? (c.exit->signaled ? "signal " : "code ") + std::to_string(c.exit->code)
                                            : std::string("unknown")}});
  }
  const nlohmann::json world_result = read_json(options.out_dir + "/world_result.json");
  if (world_result.empty()) {
    std::cerr << "swarm: error: the world exited (" << (world_exit.signaled ? "signal " : "code ")
              << world_exit.code << ") without results; see " << options.out_dir << "/logs/world.log\n";
    return interrupted ? 130 : 1;
  }
  Trajectories trajectories;
  try {
    trajectories = read_poses_csv(options.out_dir + "/poses.csv");
  } catch (const std::exception& e) {
    std::cerr << "swarm: error: " << e.what() << "\n";
    return 1;
  }
  // Formation metrics over time (metrics.csv) and each group's convergence (into summary.json).
  const Timeline timeline = compute_timeline(formation_specs(scenario), trajectories);
  try {
    write_metrics_csv(timeline, options.out_dir + "/metrics.csv");
  } catch (const std::exception& e) {
    std::cerr << "swarm: error: " << e.what() << "\n";
    return 1;
  }
  nlohmann::json summary = make_summary(scenario, world_result, trajectories, process_list, timeline);
  merge_agent_reports(summary, options.out_dir + "/agents", run_token);
  summary["run_token"] = run_token;
  summary["domain"] = domain;
  summary["discovery"] = discovery;
  summary["transport"] = wire::to_string(*transport);
  // Fast DDS files in /dev/shm that no live process held once everything had stopped, removed here: 0 when
  // every participant (the discovery server's too) closed cleanly.
  summary["stale_shm_removed"] = stale_shm_removed;
  summary["faults"]["injected"] = supervisor.injected();
  summary["faults"]["agent_exits"] = supervisor.exits();
  std::ofstream(options.out_dir + "/summary.json") << summary.dump(2) << "\n";

  const bool completed = summary.value("completed", false);
  if (options.progress) {
    std::cerr << "swarm: " << (completed ? "completed" : "stopped") << " " << summary["ticks"] << " ticks in "
              << summary["wall_time"].get<double>() << " s wall; results in " << options.out_dir << "\n";
  }
  // --report: the plots too, also of an incomplete run; a failed report fails the run's exit code.
  const bool report_ok = !options.report || make_report(options.out_dir) == 0;
  if (interrupted) return 130;
  return completed && report_ok ? 0 : 1;
}

}  // namespace swarm::orchestrator
