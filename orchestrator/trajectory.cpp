#include "orchestrator/trajectory.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace swarm::orchestrator {

Trajectories read_poses_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  if (line != "time,tick,robot,kind,x,y,z,yaw,alive") throw std::runtime_error(path + ":1: unexpected header");
  Trajectories out;
  std::size_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::stringstream fields(line);
    std::vector<std::string> f;
    std::string field;
    while (std::getline(fields, field, ',')) f.push_back(field);
    if (f.size() != 9) throw std::runtime_error(path + ":" + std::to_string(number) + ": expected 9 fields");
    PoseRow row;
    try {
      row.time = std::stod(f[0]);
      row.tick = static_cast<std::uint32_t>(std::stoul(f[1]));
      row.robot = f[2];
      row.kind = f[3];
      row.x = std::stod(f[4]);
      row.y = std::stod(f[5]);
      row.z = std::stod(f[6]);
      row.yaw = std::stod(f[7]);
      row.alive = f[8] == "1";
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": malformed number");
    }
    if (out.ticks.empty() || out.ticks.back() != row.tick) {
      out.ticks.push_back(row.tick);
      out.times.push_back(row.time);
    }
    out.by_robot[row.robot].push_back(row);
  }
  return out;
}

}  // namespace swarm::orchestrator
