#include "orchestrator/supervisor.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <swarm_control/swarm_controlPubSubTypes.h>
#include <unistd.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/shm_cleanup.hpp"
#include "idl/topics.hpp"

namespace swarm::orchestrator {

Supervisor::Supervisor(ProcessGroup& processes, AgentTable& agents, std::string out_dir, Clock::time_point started)
    : processes_(processes), agents_(agents), out_dir_(std::move(out_dir)), started_(started) {}

double Supervisor::wall() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

AgentEntry* Supervisor::find(const std::string& robot) {
  for (auto& agent : agents_) {
    if (agent.robot == robot) return &agent;
  }
  return nullptr;
}

void Supervisor::reap() {
  for (std::size_t index : processes_.poll()) {
    for (const auto& agent : agents_) {
      if (agent.child == index) record_exit(agent.robot, index);
    }
  }
}

void Supervisor::record_exit(const std::string& robot, std::size_t index) {
  const Child& c = processes_.child(index);
  const std::string how = (c.exit->signaled ? "signal " : "code ") + std::to_string(c.exit->code);
  nlohmann::json exit = {{"robot", robot}, {"pid", c.pid}, {"exit", how}, {"wall_time", wall()},
                         {"time", have_status_ ? latest_.time() : 0.0}};
  // Killed at a moment the world fixed (lockstep fault gate): dated by it, not by when the exit was seen.
  if (const auto at = killed_at_.find(c.pid); at != killed_at_.end()) {
    exit["time"] = at->second.time;
    exit["tick"] = at->second.tick;
  }
  // In order of (time, robot), not of reaping: in lockstep two agents killed at nearby ticks are reaped in an
  // order the wall clock decides. (Reaping order is time order anyway when the status dates the exits.)
  auto later = [&exit](const nlohmann::json& e) {
    const double t = e["time"].get<double>(), u = exit["time"].get<double>();
    return t > u || (t == u && e["robot"].get<std::string>() > exit["robot"].get<std::string>());
  };
  exits_.insert(std::find_if(exits_.begin(), exits_.end(), later), std::move(exit));
  spdlog::warn("agent {} (pid {}) exited ({}); see {}", robot, c.pid, how, c.log_path);
  if (c.exit->signaled || c.exit->code != 0) wire::clean_stale_shm({c.pid});  // as unclean_exit_pids()
}

void Supervisor::observe(const swarm_msgs::msg::WorldStatus& status) {
  latest_ = status;
  have_status_ = true;
}

nlohmann::json Supervisor::apply(const std::string& action, const std::string& robot, const std::string& source,
                                 std::optional<FaultMoment> at) {
  AgentEntry* agent = find(robot);
  if (agent == nullptr) return {{"ok", false}, {"message", "no robot '" + robot + "' in this run"}};
  const bool running = processes_.child(agent->child).running();
  const pid_t pid = processes_.child(agent->child).pid;
  std::string message;
  if (action == "kill") {
    if (!running) return {{"ok", false}, {"message", robot + " is not running"}};
    if (at) killed_at_.emplace(pid, *at);  // the first fault that killed it dates its exit
    processes_.signal(agent->child, SIGKILL);
    message = robot + ": killed (pid " + std::to_string(pid) + ")";
  } else if (action == "stop") {
    if (!running) return {{"ok", false}, {"message", robot + " is not running"}};
    processes_.signal(agent->child, SIGSTOP);
    agent->stopped = true;
    message = robot + ": stopped (pid " + std::to_string(pid) + ")";
  } else if (action == "cont") {
    if (!running) return {{"ok", false}, {"message", robot + " is not running"}};
    processes_.signal(agent->child, SIGCONT);
    agent->stopped = false;
    message = robot + ": continued (pid " + std::to_string(pid) + ")";
  } else if (action == "restart") {
    if (running) {
      if (at) killed_at_.emplace(pid, *at);  // the first fault that killed it dates its exit
      processes_.signal(agent->child, SIGCONT);
      processes_.signal(agent->child, SIGTERM);
      if (!processes_.wait(agent->child, std::chrono::milliseconds(2000))) {
        processes_.signal(agent->child, SIGKILL);
        processes_.wait(agent->child, std::chrono::milliseconds(2000));
      }
      // wait() collected the exit itself, so reap()'s poll would never report it: recorded here. (In lockstep
      // an agent killed at one gate can be restarted at the next before the watch loop reaped it.)
      if (processes_.child(agent->child).exit) record_exit(robot, agent->child);
      reap();
    }
    ++agent->restarts;
    agent->stopped = false;
    try {
      agent->child = processes_.start(robot, agent->argv,
                                      out_dir_ + "/logs/" + robot + ".restart" + std::to_string(agent->restarts) + ".log");
    } catch (const std::exception& e) {
      return {{"ok", false}, {"message", robot + ": restart failed: " + e.what()}};
    }
    message = robot + ": restarted (pid " + std::to_string(processes_.child(agent->child).pid) + ")";
  } else {
    return {{"ok", false}, {"message", "unknown action '" + action + "' (kill, stop, cont, restart, status)"}};
  }
  injected_.push_back({{"action", action}, {"robot", robot}, {"source", source}, {"pid", pid},
                       {"wall_time", wall()},
                       {"time", at ? at->time : have_status_ ? latest_.time() : 0.0},
                       {"tick", at ? at->tick : have_status_ ? latest_.tick() : 0u}});
  spdlog::info("{} ({})", message, source);
  return {{"ok", true}, {"message", message}};
}

nlohmann::json Supervisor::status() const {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& agent : agents_) {
    const Child& c = processes_.child(agent.child);
    nlohmann::json r = {{"robot", agent.robot},
                        {"kind", agent.kind},
                        {"pid", c.pid},
                        {"process", c.running() ? (agent.stopped ? "stopped" : "running") : "exited"},
                        {"restarts", agent.restarts}};
    if (have_status_) {
      for (const auto& rs : latest_.robot_status()) {
        if (rs.robot().to_string() != agent.robot) continue;
        r["alive"] = rs.alive();
        r["last_command_tick"] = rs.last_command_tick();
        r["commands_received"] = rs.commands_received();
        r["commands_missed"] = rs.commands_missed();
        r["commands_rejected"] = rs.commands_rejected();
      }
    }
    robots.push_back(r);
  }
  nlohmann::json out = {{"ok", true}, {"robots", robots}, {"wall_time", wall()}};
  if (have_status_) {
    out["tick"] = latest_.tick();
    out["time"] = latest_.time();
    out["real_time_factor"] = latest_.real_time_factor();
    out["alive"] = latest_.alive();
  }
  return out;
}

nlohmann::json Supervisor::handle(const std::string& request) {
  std::istringstream words(request);
  std::string action, robot, extra;
  words >> action >> robot >> extra;
  if (action == "status" && robot.empty()) return status();
  if (action.empty() || robot.empty() || !extra.empty()) {
    return {{"ok", false}, {"message", "expected 'status' or '<kill|stop|cont|restart> ROBOT'"}};
  }
  return apply(action, robot, "command");
}

// ---- the fault gate ----------------------------------------------------------------------------------------
namespace msg = swarm_msgs::msg;

struct FaultGateServer::Wire {
  Wire(int domain, FaultGateServer& server)
      : participant(wire::ParticipantOptions{domain, "swarm_orchestrator_faults", true}),
        done(participant, wire::fault_gate_done_topic(), wire::control_writer_qos()),
        gates(participant, wire::fault_gate_topic(), wire::control_reader_qos(), [&server](const msg::FaultGate& g) {
          {
            std::lock_guard<std::mutex> lock(server.mutex_);
            server.waiting_ = g.tick();
          }
          const char byte = 1;
          [[maybe_unused]] const ssize_t n = ::write(server.pipe_[1], &byte, 1);  // full pipe: already woken
        }) {}
  wire::Participant participant;
  wire::Writer<msg::FaultGateDone, msg::FaultGateDonePubSubType> done;
  wire::Reader<msg::FaultGate, msg::FaultGatePubSubType> gates;
};

FaultGateServer::FaultGateServer(int domain, const scenario::Scenario& scenario)
    : faults_(scenario.faults), ticks_per_second_(scenario.experiment.ticks_per_second) {
  if (::pipe2(pipe_, O_NONBLOCK | O_CLOEXEC) != 0) throw std::runtime_error("fault gate: no pipe");
  wire_ = std::make_unique<Wire>(domain, *this);
}

FaultGateServer::~FaultGateServer() {
  wire_.reset();
  ::close(pipe_[0]);
  ::close(pipe_[1]);
}

int FaultGateServer::fd() const { return pipe_[0]; }

bool FaultGateServer::world_has_gated() {
  std::lock_guard<std::mutex> lock(mutex_);
  return waiting_.has_value();
}

void FaultGateServer::serve(Supervisor& supervisor) {
  char drain[64];
  while (::read(pipe_[0], drain, sizeof drain) > 0) {
  }
  std::optional<std::uint32_t> tick;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tick = waiting_;
  }
  if (!tick || (answered_ && *answered_ >= *tick)) return;
  // The tick's simulated time as the world computes it (World::time: tick * tick period).
  const FaultMoment at{*tick, *tick * (1.0 / ticks_per_second_)};
  msg::FaultGateDone done;
  done.tick(*tick);
  while (next_ < faults_.size() && scenario::fault_tick(faults_[next_].time, ticks_per_second_) <= *tick) {
    const scenario::FaultDef& fault = faults_[next_++];
    const nlohmann::json result =
        supervisor.apply(scenario::to_string(fault.action), fault.robot, fault.chaos ? "chaos" : "schedule", at);
    if (!result["ok"].get<bool>()) spdlog::warn("scheduled fault at tick {}: {}", *tick, result["message"].get<std::string>());
    done.ok().push_back(result["ok"].get<bool>());
  }
  done.applied(static_cast<std::uint32_t>(next_));
  wire_->done.write(done);
  answered_ = tick;
}

}  // namespace swarm::orchestrator
