#pragma once
// Child processes of the orchestrator: started with their output in a log file, tied to the orchestrator's
// life (PR_SET_PDEATHSIG: if `swarm` is killed, even with SIGKILL, its children get their stop signal, SIGTERM
// unless their StopPolicy says otherwise, and close their DDS participants cleanly), reaped, and stopped with a
// grace period before SIGKILL. A child inherits only stdin, stdout and stderr.
#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace swarm::orchestrator {

struct ChildExit {
  bool signaled = false;
  int code = 0;    // exit code, or the signal number when signaled
};

// How a child is asked to stop, by stop_all() and when the orchestrator dies (PR_SET_PDEATHSIG).
struct StopPolicy {
  int signal = SIGTERM;
  // Stopped in a second round, once every other child has exited (or was killed): a service the others talk
  // to until they close their participants, such as the discovery server.
  bool after_others = false;
};

struct Child {
  std::string name;               // e.g. "world", "fb0"
  std::vector<std::string> argv;
  StopPolicy stop;
  std::string log_path;
  pid_t pid = -1;
  std::optional<ChildExit> exit;  // set once reaped
  bool running() const { return pid > 0 && !exit; }
};

class ProcessGroup {
 public:
  ProcessGroup() = default;
  ~ProcessGroup();  // stops whatever is still running
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  // Starts argv[0] with argv; stdout and stderr go to log_path. Returns the child's index. Throws on failure.
  std::size_t start(const std::string& name, const std::vector<std::string>& argv, const std::string& log_path,
                    const StopPolicy& stop = {});

  // Reaps children that exited, without blocking. Returns the indices reaped by this call.
  std::vector<std::size_t> poll();
  // Blocks up to `timeout` for child `index` to exit.
  bool wait(std::size_t index, std::chrono::milliseconds timeout);

  void signal(std::size_t index, int signo);
  // Each running child's stop signal (SIGTERM unless its StopPolicy says otherwise), then SIGKILL to those still
  // running after `grace`; children stopped `after_others` get the same treatment once the rest are gone, with
  // a grace of their own.
  void stop_all(std::chrono::milliseconds grace);

  const Child& child(std::size_t index) const { return children_[index]; }
  std::size_t size() const { return children_.size(); }
  // Pids of children that did not exit 0: killed by a signal, or ended with an error (an abort inside Fast DDS, an
  // uncaught exception...). Any of them may have left shared-memory segments behind (clean_stale_shm).
  std::vector<pid_t> unclean_exit_pids() const;

 private:
  std::vector<Child> children_;
};

// Directory holding the running executable (to find swarm_world and swarm_agent beside swarm).
std::string executable_dir();

}  // namespace swarm::orchestrator
