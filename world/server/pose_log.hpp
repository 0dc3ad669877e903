#pragma once
// poses.csv, the public trajectory contract: `time,tick,robot,kind,x,y,z,yaw,alive`, one row per robot per
// logged tick, metres and radians with fixed precision so lockstep reruns are byte-identical.
#include <cstdio>
#include <string>

#include "world/world.hpp"

namespace swarm::world {

class PoseLog {
 public:
  explicit PoseLog(const std::string& path);
  ~PoseLog();
  PoseLog(const PoseLog&) = delete;
  PoseLog& operator=(const PoseLog&) = delete;

  void append(const World& world);
  void flush();

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace swarm::world
