#pragma once
// Reading poses.csv back (header `time,tick,robot,kind,x,y,z,yaw,alive`).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace swarm::orchestrator {

struct PoseRow {
  double time = 0;
  std::uint32_t tick = 0;
  std::string robot;
  std::string kind;
  double x = 0, y = 0, z = 0, yaw = 0;
  bool alive = true;
};

struct Trajectories {
  std::vector<std::uint32_t> ticks;                      // logged ticks, ascending
  std::vector<double> times;
  std::map<std::string, std::vector<PoseRow>> by_robot;  // one row per logged tick
};

// Throws std::runtime_error naming the file and line on a malformed file.
Trajectories read_poses_csv(const std::string& path);

}  // namespace swarm::orchestrator
