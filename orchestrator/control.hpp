#pragma once
// The control channel of a running `swarm run`: a Unix-domain socket through which a second shell says
// `swarm kill fb1`, `swarm stop fb1`, `swarm cont fb1`, `swarm restart fb1` or `swarm status`.
// One request line in, one JSON line out. Runs register themselves under /tmp/swarm-<uid>/ so that a client
// finds the run by its orchestrator pid, or the only run there is.
#include <sys/types.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace swarm::orchestrator {

// /tmp/swarm-<uid> (created 0700 on demand).
std::string control_dir();
std::string control_socket_path(pid_t orchestrator_pid);

class ControlServer {
 public:
  // Binds /tmp/swarm-<uid>/<pid>.sock and writes <pid>.json with `info` beside it. Throws on failure.
  ControlServer(const nlohmann::json& info);
  ~ControlServer();  // removes both files
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  int fd() const { return listen_fd_; }
  // Accepts one pending client (non-blocking) and reads its request line; empty if none or malformed.
  // The client stays open until reply().
  std::optional<std::string> accept_request();
  void reply(const nlohmann::json& response);

 private:
  int listen_fd_ = -1;
  int client_fd_ = -1;
  std::string socket_path_, info_path_;
};

// The runs registered under control_dir() whose orchestrator is still alive: their info JSON.
std::vector<nlohmann::json> list_runs();

// Sends `request` to the run of orchestrator `pid` (or the only live run when pid is empty) and returns its
// response. Throws std::runtime_error with a one-line message when no run answers.
nlohmann::json send_control(std::optional<pid_t> pid, const std::string& request);

}  // namespace swarm::orchestrator
