#include "orchestrator/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace swarm::orchestrator {

ProcessGroup::~ProcessGroup() { stop_all(std::chrono::milliseconds(2000)); }

std::size_t ProcessGroup::start(const std::string& name, const std::vector<std::string>& argv,
                                const std::string& log_path, const StopPolicy& stop) {
  if (argv.empty()) throw std::invalid_argument("empty argv for " + name);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error("cannot open " + log_path + ": " + std::strerror(errno));

  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  }
  if (pid == 0) {
    // Child: die with the orchestrator, whatever kills it.
    ::prctl(PR_SET_PDEATHSIG, stop.signal);
    if (::getppid() != parent) ::_exit(127);  // the orchestrator died before prctl took effect
    ::setpgid(0, 0);  // own process group: a Ctrl-C on the terminal reaches the orchestrator only
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    // Nothing else of the orchestrator's goes along: its own DDS participant's sockets and shared-memory
    // descriptors are not close-on-exec, and a child holding them would keep them alive past the orchestrator.
    ::close_range(3, ~0U, 0);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execv(args[0], args.data());
    const char* msg = "exec failed\n";
    (void)!::write(STDERR_FILENO, msg, std::strlen(msg));
    ::_exit(127);
  }
  ::close(log_fd);
  Child child;
  child.name = name;
  child.argv = argv;
  child.log_path = log_path;
  child.pid = pid;
  child.stop = stop;
  children_.push_back(std::move(child));
  return children_.size() - 1;
}

namespace {
ChildExit decode(int status) {
  ChildExit exit;
  if (WIFSIGNALED(status)) {
    exit.signaled = true;
    exit.code = WTERMSIG(status);
  } else {
    exit.code = WEXITSTATUS(status);
  }
  return exit;
}
}  // namespace

std::vector<std::size_t> ProcessGroup::poll() {
  std::vector<std::size_t> reaped;
  for (std::size_t i = 0; i < children_.size(); ++i) {
    Child& c = children_[i];
    if (!c.running()) continue;
    int status = 0;
    if (::waitpid(c.pid, &status, WNOHANG) == c.pid) {
      c.exit = decode(status);
      reaped.push_back(i);
    }
  }
  return reaped;
}

bool ProcessGroup::wait(std::size_t index, std::chrono::milliseconds timeout) {
  Child& c = children_.at(index);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (c.running()) {
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.exit = decode(status);
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    // waitpid has no timeout; a short nap between checks costs nothing next to a process exit.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void ProcessGroup::signal(std::size_t index, int signo) {
  const Child& c = children_.at(index);
  if (c.running()) ::kill(c.pid, signo);
}

void ProcessGroup::stop_all(std::chrono::milliseconds grace) {
  for (const bool after_others : {false, true}) {
    for (const Child& c : children_) {
      if (c.running() && c.stop.after_others == after_others) {
        ::kill(c.pid, SIGCONT);  // a stopped child cannot handle its stop signal
        ::kill(c.pid, c.stop.signal);
      }
    }
    const auto deadline = std::chrono::steady_clock::now() + grace;
    for (std::size_t i = 0; i < children_.size(); ++i) {
      if (children_[i].stop.after_others != after_others) continue;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline -
                                                                              std::chrono::steady_clock::now());
      if (!wait(i, std::max(left, std::chrono::milliseconds(0)))) {
        ::kill(children_[i].pid, SIGKILL);
        wait(i, std::chrono::milliseconds(2000));
      }
    }
  }
}

std::vector<pid_t> ProcessGroup::unclean_exit_pids() const {
  std::vector<pid_t> pids;
  for (const auto& c : children_) {
    if (c.exit && (c.exit->signaled || c.exit->code != 0)) pids.push_back(c.pid);
  }
  return pids;
}

std::string executable_dir() {
  char buffer[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buffer, sizeof(buffer) - 1);
  if (n <= 0) return ".";
  std::string path(buffer, static_cast<std::size_t>(n));
  return path.substr(0, path.find_last_of('/'));
}

}  // namespace swarm::orchestrator
