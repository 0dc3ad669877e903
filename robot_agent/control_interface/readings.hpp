#pragma once
// What a controller sees of its robot: the control-interface face of each device (ARGoS's ci_* sensors and
// actuators). Plain values, no DDS and nothing of the world server: the same controller runs against the
// world or a hardware bridge, and is unit-tested with hand-made readings.
#include <array>
#include <cstdint>
#include <vector>

namespace swarm::agent {

constexpr std::size_t kRabPayloadBytes = 10;
constexpr std::size_t kProximitySensors = 24;
constexpr std::size_t kGroundSensors = 4;
constexpr std::size_t kLeds = 12;

using RabPayload = std::array<std::uint8_t, kRabPayloadBytes>;

// Range-and-bearing packet as received (ARGoS CCI_RangeAndBearingSensor::SPacket).
struct RabReading {
  double range = 0;               // m
  double horizontal_bearing = 0;  // rad, robot frame, counter-clockwise from the heading
  double vertical_bearing = 0;    // rad, elevation above the robot's horizontal plane
  RabPayload data{};
};

struct ProximityReading {
  double value = 0;  // [0, 1], 0 = nothing in range, grows as the obstacle gets closer
  double angle = 0;  // rad, robot frame
};

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

// One blob of the omnidirectional camera (ARGoS CCI_ColoredBlobOmnidirectionalCameraSensor::SBlob): a lit LED
// of another robot. Unlike ARGoS (cm), the distance is in metres.
struct BlobReading {
  Rgb color;
  double distance = 0;  // m, horizontal, from the robot's centre
  double angle = 0;     // rad, robot frame, counter-clockwise from the heading
};

struct FootBotReadings {
  std::uint32_t tick = 0;
  double time = 0;                                    // simulated s
  Pose2 pose;                                         // positioning sensor
  std::array<ProximityReading, kProximitySensors> proximity{};
  std::array<double, kGroundSensors> ground{};         // floor brightness [0, 1]: front-left, back-left, back-right, front-right
  std::vector<RabReading> rab;
  std::vector<BlobReading> camera;                    // nearest first; empty when the camera is not enabled
};

struct FootBotActions {
  double left_wheel_speed = 0;   // rad/s, alpha_2' (eq. 13)
  double right_wheel_speed = 0;  // rad/s, alpha_1': wheel 1 is the right wheel (eq. 5 turns CCW for a1' > a2')
  RabPayload rab_data{};
  // LED i sits at 15 + 30 i degrees from the heading; all off (0, 0, 0) is invisible to cameras.
  std::array<Rgb, kLeds> leds{};
};

enum class FlightState { Landed, TakingOff, Flying, Landing };

struct EyeBotReadings {
  std::uint32_t tick = 0;
  double time = 0;
  double x = 0, y = 0, z = 0, yaw = 0;  // positioning sensor
  double altitude = 0;                  // altitude sensor
  FlightState flight_state = FlightState::Landed;
  std::vector<RabReading> rab;          // 3D relative positions of neighbours
};

enum class FlightMode { Hold, GoTo, Velocity, Land };

struct EyeBotActions {
  FlightMode mode = FlightMode::Hold;
  double x = 0, y = 0, z = 0;   // GoTo target; z is also the altitude held in Velocity mode
  double vx = 0, vy = 0;        // Velocity mode, world frame, m/s
  double yaw = 0;
  RabPayload rab_data{};
  std::array<Rgb, kLeds> leds{};
};

}  // namespace swarm::agent
