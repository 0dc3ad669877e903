#pragma once
// Foot-bot motor ground sensors (ARGoS footbot_motor_ground): 4 downward-looking sensors near the wheels, each
// reading the brightness of the floor point under it, in [0, 1] (0 black, 1 white). The floor is a colour with
// markers painted over it (circles, rectangles, lines), the world-side copy of the scenario's <floor>.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace swarm::world {

struct FloorMarker {
  enum class Shape { Circle, Rectangle, Line };
  Shape shape = Shape::Circle;
  Eigen::Vector2d center{0, 0};          // circle, rectangle
  double radius = 0;                     // circle
  Eigen::Vector2d half_extents{0, 0};    // rectangle
  double yaw = 0;                        // rectangle
  Eigen::Vector2d from{0, 0}, to{0, 0};  // line: the points within width / 2 of the segment from-to, ends square
  double width = 0;                      // line
  double brightness = 1;                 // [0, 1], floor_brightness() of its colour
};

// Painted in order: where markers overlap, the last one wins.
struct Floor {
  double brightness = 1;                 // where no marker lies
  std::vector<FloorMarker> markers;
};

// ARGoS's grey-scale conversion (CColor::ToGrayScale, ITU-R 601 luma) scaled to [0, 1]:
// (0.299 r + 0.587 g + 0.114 b) / 255.
double color_brightness(std::uint8_t r, std::uint8_t g, std::uint8_t b);

// True when the world point p lies on the marker (its boundary included).
bool marker_covers(const FloorMarker& marker, const Eigen::Vector2d& p);
// Brightness of the floor at the world point p.
double floor_brightness(const Floor& floor, const Eigen::Vector2d& p);

struct GroundSensorParams {
  // Sensor positions in the robot frame (x forward, y left), m: ARGoS's foot-bot motor ground sensors, in its
  // reading order: front-left, back-left, back-right, front-right.
  std::array<Eigen::Vector2d, 4> positions{{{0.063, 0.0116}, {-0.063, 0.0116}, {-0.063, -0.0116}, {0.063, -0.0116}}};
  double noise_level = 0;                // uniform noise in [-noise_level, noise_level], then clamped to [0, 1]
};

GroundSensorParams default_ground_sensor();

using GroundScan = std::array<double, 4>;

// Readings of a robot at (position, yaw). Draws one portable_uniform per sensor when noise_level > 0, none
// otherwise (a noiseless reading is exact and leaves `rng` untouched).
GroundScan sense_ground(const GroundSensorParams& params, const Floor& floor, const Eigen::Vector2d& position,
                        double yaw, std::mt19937_64& rng);

}  // namespace swarm::world
