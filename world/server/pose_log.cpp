#include "world/server/pose_log.hpp"

#include <cmath>
#include <stdexcept>

namespace swarm::world {
namespace {
// "-0.000000" and "0.000000" would make equal trajectories differ byte-wise.
double no_negative_zero(double value) { return value == 0.0 ? 0.0 : value; }
double rounded(double value) { return no_negative_zero(std::round(value * 1e6) / 1e6); }
}  // namespace

PoseLog::PoseLog(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error("cannot write " + path);
  std::fputs("time,tick,robot,kind,x,y,z,yaw,alive\n", file_);
}

PoseLog::~PoseLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void PoseLog::append(const World& world) {
  for (std::size_t i = 0; i < world.robot_count(); ++i) {
    const RobotPose p = world.pose(i);
    const auto& def = world.robot(i);
    std::fprintf(file_, "%.3f,%u,%s,%s,%.6f,%.6f,%.6f,%.6f,%d\n", world.time(), world.tick(), def.id.c_str(),
                 scenario::to_string(def.kind), rounded(p.x), rounded(p.y), rounded(p.z), rounded(p.yaw),
                 world.alive(i) ? 1 : 0);
  }
}

void PoseLog::flush() { std::fflush(file_); }

}  // namespace swarm::world
