#pragma once
// Internal to swarm_scenario: the one table of what the loader accepts. The allowed ranges and device names
// below, and the defaults in the struct initialisers of scenario.hpp, are what the loader validates against
// and what the catalog (scenario/catalog.hpp, `swarm_world --list`) prints, so the two cannot drift apart.
#include <cstdint>
#include <limits>

#include "scenario/xml_reader.hpp"

namespace swarm::scenario::detail {

inline constexpr std::uint64_t kMaxRobots = 10000;

// Allowed ranges, as the struct comments in scenario.hpp state them. Defaults live in the struct initialisers.
inline const RealRange kLength{0, 1e7};  // s; 0 = unbounded
inline const IntRange kTicksPerSecond{1, 1000};
inline const IntRange kSeed{0, std::numeric_limits<std::uint64_t>::max()};
inline const IntRange kThreads{0, 1024};
inline const RealRange kArenaSize{0, 10000, true, false};
inline const RealRange kBoxSize{0, 10000, true, false};
inline const RealRange kCylinderSize{0, 10000, true, false};
inline const RealRange kMarkerSize{0, 10000, true, false};
inline const RealRange kRabRange{0, 100, true, false};
inline const IntRange kQuantity{1, kMaxRobots};
inline const IntRange kMaxTrials{1, 100000};
inline constexpr std::uint64_t kDefaultMaxTrials = 100;  // ARGoS's
inline const IntRange kBaseNum{0, 1000000000};
inline const IntRange kIterations{1, 100};
inline const RealRange kUnitInterval{0, 1};
inline const RealRange kTimeout{0, 60, true, false};
inline const IntRange kLogEvery{1, 100000};
inline const RealRange kReadingSpread{0, 0.9};
inline const RealRange kCameraRange{0, 10, true, false};

inline constexpr const char* kRobotKinds[] = {"foot-bot", "eye-bot"};
// ARGoS device names. ARGoS has no eye-bot altimeter; ours is named after its robot as ARGoS names
// robot-specific devices (footbot_proximity, eyebot_proximity).
inline constexpr const char* kSensors[] = {"positioning",          "footbot_proximity", "range_and_bearing",
                                           "footbot_motor_ground", "eyebot_altitude",
                                           "colored_blob_omnidirectional_camera"};
inline constexpr const char* kActuators[] = {"differential_steering", "range_and_bearing", "leds",
                                             "quadrotor_position", "quadrotor_speed"};
inline constexpr const char* kMedia[] = {"range_and_bearing"};
inline constexpr const char* kFloorMarkers[] = {"circle", "rectangle", "line"};

}  // namespace swarm::scenario::detail
