#pragma once
// leds.csv: the 12 RGB LEDs of every robot, as changes. Header `time,tick,robot,led,r,g,b`; a row for each LED
// whose colour differs from the one last written (all LEDs start off, 0,0,0, and are not written until they
// change), so a swarm whose LEDs hold still adds nothing. The row's tick is the first whose readings (a
// camera's blobs) show the new colour. Deterministic, so lockstep reruns are byte-identical.
#include <cstdio>
#include <string>
#include <vector>

#include "world/world.hpp"

namespace swarm::world {

class LedLog {
 public:
  explicit LedLog(const std::string& path);
  ~LedLog();
  LedLog(const LedLog&) = delete;
  LedLog& operator=(const LedLog&) = delete;

  // Writes the LEDs that changed since the last call (or since all off, at the first).
  void append(const World& world);
  void flush();

 private:
  std::FILE* file_ = nullptr;
  std::vector<LedColors> last_;
};

}  // namespace swarm::world
