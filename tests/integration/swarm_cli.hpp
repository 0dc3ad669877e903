#pragma once
// Runs the real `swarm` binary as a child process for the integration tests, with its stderr captured.
#include <dirent.h>
#include <gtest/gtest.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>
#include <poll.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/shm_cleanup.hpp"
#include "idl/topics.hpp"
#include "orchestrator/process.hpp"

namespace swarm::testing {

namespace msg = swarm_msgs::msg;

// A DDS domain for one test of this process: spread by pid so that test runs on one machine at the same time
// (several build trees, several developers) do not hear each other's worlds.
inline int test_domain(int offset) { return 20 + (static_cast<int>(::getpid()) * 7 + offset) % 150; }

inline std::string bin(const std::string& name) { return std::string(SWARM_BIN_DIR) + "/" + name; }
inline std::string source(const std::string& path) { return std::string(SWARM_SOURCE_DIR) + "/" + path; }

// A fresh output directory per test under the build tree's temp area.
inline std::string fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("swarm_it_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct CliResult {
  int exit_code = -1;
  bool signaled = false;
  std::string output;  // stdout + stderr
};

// Starts `swarm args...`; the caller may watch it run before calling finish().
class SwarmCli {
 public:
  SwarmCli(const std::vector<std::string>& args, const std::string& log) : log_(log) {
    std::vector<std::string> argv = {bin("swarm")};
    argv.insert(argv.end(), args.begin(), args.end());
    index_ = group_.start("swarm", argv, log_);
  }
  pid_t pid() const { return group_.child(index_).pid; }
  bool running() { group_.poll(); return group_.child(index_).running(); }
  void signal(int signo) { group_.signal(index_, signo); }
  CliResult finish(std::chrono::seconds timeout) {
    CliResult result;
    if (!group_.wait(index_, timeout)) {
      group_.stop_all(std::chrono::milliseconds(3000));
      result.output = "timed out\n" + read_file(log_);
      return result;
    }
    result.exit_code = group_.child(index_).exit->code;
    result.signaled = group_.child(index_).exit->signaled;
    result.output = read_file(log_);
    return result;
  }

 private:
  orchestrator::ProcessGroup group_;
  std::size_t index_ = 0;
  std::string log_;
};

inline CliResult run_swarm(const std::vector<std::string>& args, const std::string& log,
                           std::chrono::seconds timeout = std::chrono::seconds(300)) {
  SwarmCli cli(args, log);
  return cli.finish(timeout);
}

// The world's status topic, overall and per robot: tests wait on its samples (events), never on sleeps.
class StatusProbe {
 public:
  explicit StatusProbe(int domain)
      : participant_(wire::ParticipantOptions{domain, "test_probe", true}),
        reader_(participant_, wire::world_status_topic(), wire::status_reader_qos(),
                [this](const msg::WorldStatus& s) {
                  std::lock_guard<std::mutex> lock(mutex_);
                  latest_tick_ = std::max(latest_tick_, s.tick());
                  alive_ = s.alive();
                  for (const auto& r : s.robot_status()) robots_[r.robot().to_string()] = r;
                  ++samples_;
                  changed_.notify_all();
                }) {}

  // Waits until `done(latest tick, robots)` holds.
  template <class Pred>
  bool wait_until(Pred done, std::chrono::seconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return done(latest_tick_, robots_); });
  }
  bool wait_for_tick(std::uint32_t tick, std::chrono::seconds timeout) {
    return wait_until([tick](std::uint32_t latest, const auto&) { return latest > tick; }, timeout);
  }
  // Waits until the world names agent `pid` as the owner of `robot`.
  bool wait_for_owner(const std::string& robot, pid_t pid, std::chrono::seconds timeout) {
    return wait_until(
        [&](std::uint32_t, const std::map<std::string, msg::RobotStatus>& robots) {
          auto it = robots.find(robot);
          return it != robots.end() && it->second.owner().pid() == static_cast<std::uint32_t>(pid);
        },
        timeout);
  }
  // Waits for the next status sample after this call.
  bool next(std::chrono::seconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    const std::uint64_t seen = samples_;
    return changed_.wait_for(lock, timeout, [&] { return samples_ > seen; });
  }
  std::uint32_t tick() {
    std::lock_guard<std::mutex> lock(mutex_);
    return latest_tick_;
  }
  std::uint32_t alive() {
    std::lock_guard<std::mutex> lock(mutex_);
    return alive_;
  }
  msg::RobotStatus robot(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    return robots_[id];
  }

 private:
  wire::Participant participant_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint32_t latest_tick_ = 0;
  std::uint32_t alive_ = 0;
  std::uint64_t samples_ = 0;
  std::map<std::string, msg::RobotStatus> robots_;
  wire::Reader<msg::WorldStatus, msg::WorldStatusPubSubType> reader_;
};

inline bool process_exists(pid_t pid) { return ::kill(pid, 0) == 0; }

// Pids of the running processes called `comm` (as in /proc/<pid>/comm) whose parent is `parent`.
inline std::vector<pid_t> children_named(pid_t parent, const std::string& comm) {
  std::vector<pid_t> out;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return out;
  while (dirent* entry = ::readdir(proc)) {
    const std::string name = entry->d_name;
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat("/proc/" + name + "/stat");
    std::string line;
    std::getline(stat, line);
    // pid (comm) state ppid ...
    const auto open = line.find('(');
    const auto close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    const std::string proc_comm = line.substr(open + 1, close - open - 1);
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (proc_comm == comm && (parent == 0 || ppid == parent) && state != 'Z') out.push_back(std::stoi(name));
  }
  ::closedir(proc);
  return out;
}

// Waits for any process (not only a child) to exit, through a pidfd. True if it is gone.
inline bool wait_for_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const int fd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
  if (fd < 0) return true;  // no such process
  pollfd p{fd, POLLIN, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  ::close(fd);
  return ready > 0;
}

// The pid of the orchestrator's agent for `robot` (its command line holds "--id <robot>").
inline pid_t agent_pid(pid_t orchestrator, const std::string& robot) {
  for (pid_t pid : children_named(orchestrator, "swarm_agent")) {
    const std::string cmdline = read_file("/proc/" + std::to_string(pid) + "/cmdline");
    if (cmdline.find(std::string("--id\0", 5) + robot + std::string("\0", 1)) != std::string::npos) return pid;
  }
  return -1;
}

// A scenario of `foot_bots` foot-bots running the thesis' spring_damper_line, placed uniformly in a square arena of
// side `arena` m, written to `path`. For tests about robot counts, not about behaviour.
inline void write_line_scenario(const std::string& path, int foot_bots, int arena) {
  const int half = arena / 2 - 1;
  std::ofstream(path) << R"(<?xml version="1.0" ?>
<argos-configuration>
  <framework><system threads="0"/><experiment length="5" ticks_per_second="10" random_seed="1"/></framework>
  <controllers>
    <spring_damper_line id="sdl"><actuators><differential_steering implementation="default"/>
      <range_and_bearing implementation="default"/></actuators><sensors><positioning implementation="default"/>
      <footbot_proximity implementation="default"/><range_and_bearing implementation="medium" medium="rab"/>
      </sensors><params k="7" c="1" lambda="4" d0="1"/></spring_damper_line>
  </controllers>
  <arena size=")" << arena << "," << arena << R"(,4" center="0,0,2">
    <distribute><position method="uniform" min=")" << -half << "," << -half << R"(,0" max=")" << half << ","
                      << half << R"(,0"/>
      <orientation method="uniform" min="0,0,0" max="360,0,0"/><entity quantity=")" << foot_bots
                      << R"(" max_trials="1000">
      <foot-bot id="fb" rab_range="3"><controller config="sdl"/></foot-bot></entity></distribute>
  </arena>
  <physics_engines><dynamics2d id="dyn2d" iterations="10"/></physics_engines>
  <media><range_and_bearing id="rab" check_occlusions="true" noise_std_dev="0" packet_drop_prob="0"/></media>
</argos-configuration>
)";
}

// The entry of robot `id` in summary.json's "robots", or null.
inline const nlohmann::json& robot_entry(const nlohmann::json& summary, const std::string& id) {
  for (const auto& r : summary["robots"]) {
    if (r["id"] == id) return r;
  }
  static const nlohmann::json none;
  return none;
}

// Fast DDS shared-memory files currently in /dev/shm.
inline std::set<std::string> shm_files() {
  const auto names = wire::list_fastdds_shm();
  return std::set<std::string>(names.begin(), names.end());
}

// The pids of every process a run started, from its summary.json text ("processes").
inline std::vector<pid_t> process_pids(const std::string& summary_text) {
  std::vector<pid_t> out;
  const nlohmann::json summary = nlohmann::json::parse(summary_text);  // named: it must outlive the loop
  for (const auto& p : summary["processes"]) out.push_back(p["pid"].get<pid_t>());
  return out;
}

// The processes of a finished run, from its summary.json ("processes": every child the orchestrator started),
// each expected to have exited 0 and to be gone. Returns their pids by name ("world", "discovery", robot ids).
inline std::map<std::string, pid_t> expect_clean_exits(const nlohmann::json& summary) {
  std::map<std::string, pid_t> out;
  for (const auto& process : summary["processes"]) {
    const std::string name = process["name"].get<std::string>();
    const pid_t pid = process["pid"].get<pid_t>();
    EXPECT_EQ(process["exit"], "code 0") << name;
    EXPECT_FALSE(process_exists(pid)) << "orphan " << name << " " << pid;
    out[name] = pid;
  }
  return out;
}

inline std::vector<pid_t> pids_of(const std::map<std::string, pid_t>& processes) {
  std::vector<pid_t> out;
  for (const auto& [name, pid] : processes) out.push_back(pid);
  return out;
}

inline std::vector<pid_t> concat(std::vector<pid_t> a, const std::vector<pid_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The Fast DDS files a run left behind: stale ones (no live process holds them, or data-sharing segments of the
// run's processes `pids`, all exited) that were not there `before`. Files of other DDS programs running on the
// machine at the same time (a parallel test) are live, so not counted.
inline std::vector<std::string> stale_shm(const std::set<std::string>& before, const std::vector<pid_t>& pids) {
  std::vector<std::string> out;
  for (const auto& name : wire::find_stale_shm(pids)) {
    if (!before.count(name)) out.push_back(name);
  }
  return out;
}

}  // namespace swarm::testing
