#include "orchestrator/control.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace swarm::orchestrator {
namespace {

namespace fs = std::filesystem;

sockaddr_un socket_address(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof(addr.sun_path)) throw std::runtime_error("control socket path too long: " + path);
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  return addr;
}

// Reads one line of at most `max_bytes` from fd (one request or one answer per connection, so reading past the
// newline loses nothing), waiting at most timeout_ms for each chunk. An answer to `status` is about 200 bytes per
// robot (20 KB at 100 robots), so answers get a far larger limit than requests.
std::optional<std::string> read_line(int fd, int timeout_ms, std::size_t max_bytes) {
  std::string line;
  char chunk[65536];
  while (line.size() < max_bytes) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return std::nullopt;
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n <= 0) return line.empty() ? std::nullopt : std::optional<std::string>(line);
    const char* end = static_cast<const char*>(std::memchr(chunk, '\n', static_cast<std::size_t>(n)));
    line.append(chunk, static_cast<std::size_t>((end ? end : chunk + n) - chunk));
    if (end) return line.size() <= max_bytes ? std::optional<std::string>(line) : std::nullopt;
  }
  return std::nullopt;
}

constexpr std::size_t kMaxRequestBytes = 4096;
constexpr std::size_t kMaxAnswerBytes = 256u << 20;

void write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string control_dir() {
  const std::string dir = "/tmp/swarm-" + std::to_string(::getuid());
  ::mkdir(dir.c_str(), 0700);
  return dir;
}

std::string control_socket_path(pid_t orchestrator_pid) {
  return control_dir() + "/" + std::to_string(orchestrator_pid) + ".sock";
}

ControlServer::ControlServer(const nlohmann::json& info) {
  socket_path_ = control_socket_path(::getpid());
  info_path_ = control_dir() + "/" + std::to_string(::getpid()) + ".json";
  ::unlink(socket_path_.c_str());
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw std::runtime_error("cannot create control socket: " + std::string(std::strerror(errno)));
  const sockaddr_un addr = socket_address(socket_path_);
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0 || ::listen(listen_fd_, 8) != 0) {
    const std::string why = std::strerror(errno);
    ::close(listen_fd_);
    throw std::runtime_error("cannot listen on " + socket_path_ + ": " + why);
  }
  std::ofstream(info_path_) << info.dump() << "\n";
}

ControlServer::~ControlServer() {
  if (client_fd_ >= 0) ::close(client_fd_);
  if (listen_fd_ >= 0) ::close(listen_fd_);
  ::unlink(socket_path_.c_str());
  ::unlink(info_path_.c_str());
}

std::optional<std::string> ControlServer::accept_request() {
  if (client_fd_ >= 0) {
    ::close(client_fd_);
    client_fd_ = -1;
  }
  client_fd_ = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (client_fd_ < 0) return std::nullopt;
  auto line = read_line(client_fd_, 1000, kMaxRequestBytes);
  if (!line) {
    ::close(client_fd_);
    client_fd_ = -1;
  }
  return line;
}

void ControlServer::reply(const nlohmann::json& response) {
  if (client_fd_ < 0) return;
  write_all(client_fd_, response.dump() + "\n");
  ::close(client_fd_);
  client_fd_ = -1;
}

std::vector<nlohmann::json> list_runs() {
  std::vector<nlohmann::json> runs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(control_dir(), ec)) {
    if (entry.path().extension() != ".json") continue;
    const pid_t pid = static_cast<pid_t>(std::atoi(entry.path().stem().c_str()));
    if (pid <= 0 || ::kill(pid, 0) != 0) continue;  // a run that died without cleaning up
    std::ifstream in(entry.path());
    try {
      nlohmann::json info = nlohmann::json::parse(in);
      info["pid"] = pid;
      runs.push_back(info);
    } catch (const std::exception&) {
    }
  }
  return runs;
}

nlohmann::json send_control(std::optional<pid_t> pid, const std::string& request) {
  if (!pid) {
    const auto runs = list_runs();
    if (runs.empty()) throw std::runtime_error("no swarm run is active (start one with `swarm run`)");
    if (runs.size() > 1) {
      std::string pids;
      for (const auto& r : runs) pids += (pids.empty() ? "" : ", ") + std::to_string(r["pid"].get<int>());
      throw std::runtime_error("several swarm runs are active (" + pids + "); choose one with --run PID");
    }
    pid = runs.front()["pid"].get<pid_t>();
  }
  const std::string path = control_socket_path(*pid);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("cannot create socket: " + std::string(std::strerror(errno)));
  const sockaddr_un addr = socket_address(path);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    throw std::runtime_error("no swarm run answers at " + path);
  }
  write_all(fd, request + "\n");
  const auto line = read_line(fd, 15000, kMaxAnswerBytes);
  ::close(fd);
  if (!line) throw std::runtime_error("the swarm run " + std::to_string(*pid) + " did not answer");
  return nlohmann::json::parse(*line);
}

}  // namespace swarm::orchestrator
