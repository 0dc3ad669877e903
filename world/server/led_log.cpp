#include "world/server/led_log.hpp"

#include <stdexcept>

namespace swarm::world {

LedLog::LedLog(const std::string& path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error("cannot write " + path);
  std::fputs("time,tick,robot,led,r,g,b\n", file_);
}

LedLog::~LedLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void LedLog::append(const World& world) {
  last_.resize(world.robot_count(), LedColors{});
  for (std::size_t i = 0; i < world.robot_count(); ++i) {
    const LedColors& now = world.leds(i);
    LedColors& before = last_[i];
    if (now == before) continue;
    for (std::size_t led = 0; led < now.size() / 3; ++led) {
      const std::size_t c = 3 * led;
      if (now[c] == before[c] && now[c + 1] == before[c + 1] && now[c + 2] == before[c + 2]) continue;
      std::fprintf(file_, "%.3f,%u,%s,%zu,%u,%u,%u\n", world.time(), world.tick(), world.robot(i).id.c_str(), led,
                   static_cast<unsigned>(now[c]), static_cast<unsigned>(now[c + 1]), static_cast<unsigned>(now[c + 2]));
    }
    before = now;
  }
}

void LedLog::flush() { std::fflush(file_); }

}  // namespace swarm::world
