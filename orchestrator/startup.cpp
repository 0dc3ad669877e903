#include "orchestrator/startup.hpp"

#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

namespace swarm::orchestrator {

std::string last_log_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    const auto end = line.find_last_not_of(" \t\r");
    if (end != std::string::npos) last = line.substr(0, end + 1);
  }
  constexpr std::size_t kMax = 300;
  if (last.size() > kMax) last = last.substr(0, kMax) + "...";
  return last;
}

std::string describe_exit(const ChildExit& exit) {
  if (!exit.signaled) return "exited with code " + std::to_string(exit.code);
  const char* name = ::strsignal(exit.code);
  return "was killed by signal " + std::to_string(exit.code) + (name ? std::string(" (") + name + ")" : "");
}

std::string name_robots(const std::vector<std::string>& ids) {
  constexpr std::size_t kMaxNamed = 20;
  std::string out;
  for (std::size_t i = 0; i < ids.size() && i < kMaxNamed; ++i) out += (i ? ", " : "") + ids[i];
  if (ids.size() > kMaxNamed) out += " and " + std::to_string(ids.size() - kMaxNamed) + " more";
  return out;
}

std::string exit_before_start(const std::string& name, const ChildExit& exit, const std::string& log_path) {
  const std::string who = name == "world"       ? std::string("the world")
                          : name == "discovery" ? std::string("the discovery server")
                                                : "robot " + name + "'s agent";
  const std::string line = last_log_line(log_path);
  return who + " " + describe_exit(exit) + " before the run started" +
         (line.empty() ? std::string(", with an empty log") : ": \"" + line + "\"") + " (" + log_path + ")";
}

std::string launch_deadline_message(double timeout, const std::vector<std::string>& robots,
                                    const swarm_msgs::msg::WorldStatus* startup, const std::string& out_dir) {
  std::ostringstream head;
  head << "the run did not start within " << timeout << " s (--launch-timeout): ";
  if (startup == nullptr) {
    return head.str() + "the world reported no start-up progress, so no agent is known to have connected: " +
           name_robots(robots) + " (" + out_dir + "/logs/world.log)";
  }
  if (startup->alive() >= startup->robots()) {
    return head.str() + "every agent connected, but not every one answered tick 0 (" + out_dir + "/logs/world.log)";
  }
  std::set<std::string> connected;
  for (const auto& r : startup->robot_status()) {
    if (r.alive()) connected.insert(r.robot().to_string());
  }
  // A robot past the status' 1024 entries is not known to have connected, so it is named too.
  std::vector<std::string> missing;
  for (const auto& id : robots) {
    if (!connected.count(id)) missing.push_back(id);
  }
  return head.str() + std::to_string(missing.size()) + " of " + std::to_string(robots.size()) +
         " agents never connected: " + name_robots(missing);
}

}  // namespace swarm::orchestrator
