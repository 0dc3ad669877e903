#pragma once
// What `swarm run` does to agent processes while an experiment runs: kill (SIGKILL, a crash), stop (SIGSTOP,
// a frozen robot), cont, restart, on request from `swarm kill ROBOT`, from the scenario's fault schedule, or
// noticed after the fact when someone else killed an agent. Every action and every agent exit is recorded
// for summary.json, and what a killed agent left in /dev/shm is removed at once.
#include <swarm_msgs/swarm_msgs.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "orchestrator/process.hpp"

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

class Supervisor {
 public:
  using Clock = std::chrono::steady_clock;
  Supervisor(ProcessGroup& processes, AgentTable& agents, std::string out_dir, Clock::time_point started);

  // Reaps agents that exited (whoever killed them) and cleans up after the killed ones.
  void reap();
  // Keeps the world's latest view of every robot, for `status` and for timestamps.
  void observe(const swarm_msgs::msg::WorldStatus& status);

  // action: kill | stop | cont | restart. Returns {"ok": bool, "message": one line}.
  nlohmann::json apply(const std::string& action, const std::string& robot, const std::string& source);
  // One control request line: "status" or "<action> <robot>". Returns the JSON response.
  nlohmann::json handle(const std::string& request);

  const nlohmann::json& injected() const { return injected_; }
  const nlohmann::json& exits() const { return exits_; }

 private:
  AgentEntry* find(const std::string& robot);
  nlohmann::json status() const;
  double wall() const;

  ProcessGroup& processes_;
  AgentTable& agents_;
  std::string out_dir_;
  Clock::time_point started_;
  swarm_msgs::msg::WorldStatus latest_;
  bool have_status_ = false;
  nlohmann::json injected_ = nlohmann::json::array();
  nlohmann::json exits_ = nlohmann::json::array();
};

}  // namespace swarm::orchestrator
