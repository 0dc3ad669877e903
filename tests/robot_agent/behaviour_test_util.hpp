#pragma once
// Hand-made readings for the behaviour controllers' unit tests.
#include <cmath>
#include <optional>
#include <string>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent::testing_util {

constexpr double kPi = 3.14159265358979323846;

inline ControllerContext context_for(const std::string& id) {
  ControllerContext context;
  context.robot_id = id;
  context.tick_period = 0.1;
  return context;
}

// A packet from foot-bot `index` at world position (x, y), as the robot at `pose` receives it; with the motion
// layout when `motion` is given.
inline RabReading packet_from(int index, double x, double y, const Pose2& pose,
                              std::optional<rab::MotionState> motion = std::nullopt) {
  RabReading packet;
  packet.range = std::hypot(x - pose.x, y - pose.y);
  packet.horizontal_bearing = std::atan2(y - pose.y, x - pose.x) - pose.yaw;
  packet.data = rab::encode(rab::kFootBot, index);
  if (motion) rab::encode_motion(packet.data, *motion);
  return packet;
}

inline FootBotReadings at(const Pose2& pose, double time = 0) {
  FootBotReadings readings;
  readings.pose = pose;
  readings.time = time;
  for (std::size_t s = 0; s < kProximitySensors; ++s) {
    readings.proximity[s].angle =
        std::atan2(std::sin((7.5 + 15.0 * s) * kPi / 180), std::cos((7.5 + 15.0 * s) * kPi / 180));
  }
  return readings;
}

}  // namespace swarm::agent::testing_util
