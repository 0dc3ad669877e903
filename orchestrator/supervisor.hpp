#pragma once
// What `swarm run` does to agent processes while an experiment runs: kill (SIGKILL, a crash), stop (SIGSTOP,
// a frozen robot), cont, restart, on request from `swarm kill ROBOT`, from the scenario's fault schedule, or
// noticed after the fact when someone else killed an agent. Every action and every agent exit is recorded
// for summary.json, and what a killed agent left in /dev/shm is removed at once.
#include <swarm_msgs/swarm_msgs.h>

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "orchestrator/process.hpp"
#include "scenario/scenario.hpp"

namespace swarm::orchestrator {

struct AgentEntry {
  std::string robot;
  std::string kind;
  std::vector<std::string> argv;  // to restart it the same way
  std::size_t child = 0;          // its current process in the ProcessGroup
  int restarts = 0;
  bool stopped = false;           // SIGSTOPped by us
};
using AgentTable = std::vector<AgentEntry>;

// The simulated moment a fault is applied at, when the world fixes it (the lockstep fault gate); otherwise the
// world's latest status gives it.
struct FaultMoment {
  std::uint32_t tick = 0;
  double time = 0;
};

class Supervisor {
 public:
  using Clock = std::chrono::steady_clock;
  Supervisor(ProcessGroup& processes, AgentTable& agents, std::string out_dir, Clock::time_point started);

  // Reaps agents that exited (whoever killed them) and cleans up after the killed ones.
  void reap();
  // Keeps the world's latest view of every robot, for `status` and for timestamps.
  void observe(const swarm_msgs::msg::WorldStatus& status);

  // action: kill | stop | cont | restart. Returns {"ok": bool, "message": one line}.
  nlohmann::json apply(const std::string& action, const std::string& robot, const std::string& source,
                       std::optional<FaultMoment> at = std::nullopt);
  // One control request line: "status" or "<action> <robot>". Returns the JSON response.
  nlohmann::json handle(const std::string& request);

  const nlohmann::json& injected() const { return injected_; }
  const nlohmann::json& exits() const { return exits_; }

 private:
  AgentEntry* find(const std::string& robot);
  void record_exit(const std::string& robot, std::size_t index);  // its exit is known
  nlohmann::json status() const;
  double wall() const;

  ProcessGroup& processes_;
  AgentTable& agents_;
  std::string out_dir_;
  Clock::time_point started_;
  swarm_msgs::msg::WorldStatus latest_;
  bool have_status_ = false;
  std::map<pid_t, FaultMoment> killed_at_;  // agents killed at a fixed moment: their exit is dated by it
  nlohmann::json injected_ = nlohmann::json::array();
  nlohmann::json exits_ = nlohmann::json::array();
};

// Lockstep: the orchestrator's half of the world's fault gate (world/server/fault_gate.hpp, idl/swarm_control.idl).
// The world stops before each tick with scheduled faults due and names the tick; serve() applies every fault due
// at or before it, through the supervisor, and answers. In realtime the watch loop fires faults from the world's
// status instead (run.cpp).
class FaultGateServer {
 public:
  FaultGateServer(int domain, const scenario::Scenario& scenario);
  ~FaultGateServer();
  FaultGateServer(const FaultGateServer&) = delete;
  FaultGateServer& operator=(const FaultGateServer&) = delete;

  // Readable when the world waits at a gate (for poll).
  int fd() const;
  // Applies the faults of the newest gate, if it has not been answered yet, and answers it.
  void serve(Supervisor& supervisor);
  // The world has stopped at a gate: it gates only once every agent is connected, so its start-up is over (a
  // fault at time 0 gates tick 0, before any agent has answered).
  bool world_has_gated();

 private:
  struct Wire;
  std::vector<scenario::FaultDef> faults_;
  int ticks_per_second_;
  std::size_t next_ = 0;  // faults_[next_] is the first not applied yet
  std::optional<std::uint32_t> answered_;
  int pipe_[2] = {-1, -1};  // the gate reader's listener wakes the watch loop through it
  std::mutex mutex_;
  std::optional<std::uint32_t> waiting_;  // the newest gate's tick, from the listener
  std::unique_ptr<Wire> wire_;            // last: destroyed first, so its listener never outlives the rest
};

}  // namespace swarm::orchestrator
