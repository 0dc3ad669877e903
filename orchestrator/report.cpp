#include "orchestrator/report.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "orchestrator/process.hpp"

extern char** environ;

namespace swarm::orchestrator {

namespace fs = std::filesystem;

std::string report_script_path() {
  return (fs::path(executable_dir()) / ".." / "share" / "swarm" / "plot_run.py").lexically_normal().string();
}

int make_report(const std::string& dir, const ReportOptions& options) {
  for (const char* name : {"poses.csv", "metrics.csv", "summary.json"}) {
    if (!fs::is_regular_file(fs::path(dir) / name)) {
      std::cerr << "swarm: error: " << dir << "/" << name << " not found (is " << dir
                << " the --out directory of a `swarm run`?)\n";
      return 2;
    }
  }
  std::string python = options.python;
  if (python.empty()) {
    const char* env = std::getenv("SWARM_PYTHON");
    python = env != nullptr && *env != '\0' ? env : "/usr/bin/python3";
  }
  const std::string script = options.script.empty() ? report_script_path() : options.script;
  if (::access(python.c_str(), X_OK) != 0) {
    std::cerr << "swarm: error: " << python
              << " not found; swarm report needs Python 3 with matplotlib (apt-get install python3-matplotlib)\n";
    return 1;
  }
  if (!fs::is_regular_file(script)) {
    std::cerr << "swarm: error: plotting script " << script << " not found (the build copies it beside bin/)\n";
    return 1;
  }
  // Python's own output (one error line from the script, or nothing) goes straight to our stderr.
  std::vector<std::string> args = {python, script, dir};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = ::posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (spawned != 0) {
    std::cerr << "swarm: error: cannot start " << python << ": " << std::strerror(spawned) << "\n";
    return 1;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      std::cerr << "swarm: error: lost the plotting process: " << std::strerror(errno) << "\n";
      return 1;
    }
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
  if (WIFSIGNALED(status)) {
    std::cerr << "swarm: error: the plotting script was killed by signal " << WTERMSIG(status) << "\n";
  }
  // Otherwise the script has printed its own one-line error.
  return 1;
}

}  // namespace swarm::orchestrator
