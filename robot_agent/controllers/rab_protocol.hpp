#pragma once
// The range-and-bearing payload the swarm controllers emit and read, so a receiver knows who a packet is from
// (the infrared link carries no sender id of its own):
//   byte 0  'S'   protocol tag (anything else is ignored)
//   byte 1  kind  0 foot-bot, 1 eye-bot
//   byte 2  index the sender's index, the trailing digits of its robot id (fb2 -> 2)
//   foot-bots (spring_damper_line) also tell their place in the chain, so that neighbours agree on it:
//   byte 3  lower  index of the linked neighbour below, 0xFF if none
//   byte 4  upper  index of the linked neighbour above, 0xFF if none
//   bytes 5-8      the bending vector (midpoint of lower and upper - own position), world frame, x then y,
//                  int16 little-endian in mm (+-32.7 m); 0 unless both links exist
//   byte 9        0 (reserved by the chain layout above)
//   the other foot-bot controllers (spring_damper_lattice, spring_damper_circle, spring_damper_leader,
//   aggregation, dispersion, flocking) send the motion layout instead, marked by the top bit of byte 9:
//   bytes 3-4 heading  the sender's yaw, world frame, int16 little-endian in units of pi/32768 rad
//   bytes 5-6 vx       the sender's commanded velocity, world frame, int16 little-endian in mm/s (+-32.7 m/s)
//   bytes 7-8 vy
//   byte 9    0x80 | count   count (0..127) is the controller's own small number (its link count, say), see
//                            each controller's header
//   A chain payload has byte 9 = 0, so the two layouts never read as each other.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/control_interface/readings.hpp"

namespace swarm::agent::rab {

constexpr std::uint8_t kTag = 'S';
constexpr std::uint8_t kFootBot = 0;
constexpr std::uint8_t kEyeBot = 1;
constexpr int kMaxIndex = 254;  // one byte, 0xFF means "no link"

struct Sender {
  std::uint8_t kind = 0;
  int index = 0;
};

inline RabPayload encode(std::uint8_t kind, int index) {
  RabPayload payload{};
  payload[0] = kTag;
  payload[1] = kind;
  payload[2] = static_cast<std::uint8_t>(index);
  return payload;
}

inline std::optional<Sender> decode(const RabPayload& payload) {
  if (payload[0] != kTag || (payload[1] != kFootBot && payload[1] != kEyeBot)) return std::nullopt;
  return Sender{payload[1], payload[2]};
}

constexpr std::uint8_t kNoLink = 0xFF;

struct ChainView {
  int lower = -1;  // -1: none
  int upper = -1;
  double bend_x = 0;  // m, world frame
  double bend_y = 0;
};

namespace detail {
inline void put_mm(RabPayload& payload, std::size_t at, double metres) {
  const double mm = std::clamp(std::round(metres * 1000), -32767.0, 32767.0);
  const auto raw = static_cast<std::uint16_t>(static_cast<std::int16_t>(mm));
  payload[at] = static_cast<std::uint8_t>(raw & 0xFF);
  payload[at + 1] = static_cast<std::uint8_t>(raw >> 8);
}
inline double get_mm(const RabPayload& payload, std::size_t at) {
  const auto raw = static_cast<std::uint16_t>(payload[at] | (payload[at + 1] << 8));
  return static_cast<std::int16_t>(raw) / 1000.0;
}
}  // namespace detail

inline void encode_chain(RabPayload& payload, const ChainView& chain) {
  payload[3] = chain.lower < 0 ? kNoLink : static_cast<std::uint8_t>(chain.lower);
  payload[4] = chain.upper < 0 ? kNoLink : static_cast<std::uint8_t>(chain.upper);
  detail::put_mm(payload, 5, chain.bend_x);
  detail::put_mm(payload, 7, chain.bend_y);
}

inline ChainView decode_chain(const RabPayload& payload) {
  ChainView chain;
  chain.lower = payload[3] == kNoLink ? -1 : payload[3];
  chain.upper = payload[4] == kNoLink ? -1 : payload[4];
  chain.bend_x = detail::get_mm(payload, 5);
  chain.bend_y = detail::get_mm(payload, 7);
  return chain;
}

// The motion layout (bytes 3-9), for controllers that tell their heading and velocity.
constexpr std::uint8_t kMotionMark = 0x80;
constexpr int kMaxMotionCount = 0x7F;

struct MotionState {
  double heading = 0;  // rad, world frame
  double vx = 0;       // m/s, world frame
  double vy = 0;
  int count = 0;       // 0..127, controller-specific
};

inline void encode_motion(RabPayload& payload, const MotionState& motion) {
  constexpr double kPi = 3.14159265358979323846;
  const double wrapped = std::atan2(std::sin(motion.heading), std::cos(motion.heading));
  const double units = std::clamp(std::round(wrapped / kPi * 32768.0), -32768.0, 32767.0);
  const auto raw = static_cast<std::uint16_t>(static_cast<std::int16_t>(units));
  payload[3] = static_cast<std::uint8_t>(raw & 0xFF);
  payload[4] = static_cast<std::uint8_t>(raw >> 8);
  detail::put_mm(payload, 5, motion.vx);  // m/s in mm/s: the same scaling as metres in mm
  detail::put_mm(payload, 7, motion.vy);
  payload[9] = static_cast<std::uint8_t>(kMotionMark | std::clamp(motion.count, 0, kMaxMotionCount));
}

// Nothing for a payload without the motion mark (a chain payload, or none at all).
inline std::optional<MotionState> decode_motion(const RabPayload& payload) {
  constexpr double kPi = 3.14159265358979323846;
  if (!(payload[9] & kMotionMark)) return std::nullopt;
  MotionState motion;
  const auto raw = static_cast<std::uint16_t>(payload[3] | (payload[4] << 8));
  motion.heading = static_cast<std::int16_t>(raw) / 32768.0 * kPi;
  motion.vx = detail::get_mm(payload, 5);
  motion.vy = detail::get_mm(payload, 7);
  motion.count = payload[9] & kMaxMotionCount;
  return motion;
}

// Why robot_id gives no index the protocol can carry, or "" if it gives one.
inline std::string index_problem(const std::string& robot_id) {
  std::size_t first = robot_id.size();
  while (first > 0 && std::isdigit(static_cast<unsigned char>(robot_id[first - 1]))) --first;
  const std::string digits = robot_id.substr(first);
  if (digits.empty()) return "its id has no trailing digits: the range-and-bearing protocol needs an index (e.g. fb2)";
  if (digits.size() > 3 || std::stoi(digits) > kMaxIndex) {
    return "index " + digits + " does not fit the one-byte range-and-bearing index (0.." +
           std::to_string(kMaxIndex) + ")";
  }
  return "";
}

// The index a robot announces: the trailing decimal digits of its id ("fb2" -> 2, "eb10" -> 10).
inline int robot_index(const std::string& robot_id) {
  const std::string problem = index_problem(robot_id);
  if (!problem.empty()) {
    throw ParameterError("robot id '" + robot_id + "': " + problem);
  }
  std::size_t first = robot_id.size();
  while (first > 0 && std::isdigit(static_cast<unsigned char>(robot_id[first - 1]))) --first;
  return std::stoi(robot_id.substr(first));
}

// ControllerInfo::check_robot of every controller that speaks this protocol: its index must fit the one byte,
// checked when the scenario is validated rather than by the agent, which could only exit at start-up.
inline void check_robot(const RobotPlan& robot) {
  const std::string problem = index_problem(robot.robot_id);
  if (!problem.empty()) throw ParameterError(problem);
}

}  // namespace swarm::agent::rab
