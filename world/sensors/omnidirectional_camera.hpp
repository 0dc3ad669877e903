#pragma once
// Foot-bot omnidirectional camera as ARGoS's colored_blob_omnidirectional_camera (rot_z_only): the camera looks
// at the floor around the robot through a mirror and segments the lit LEDs of other robots into coloured blobs,
// one per LED, each with its horizontal distance and its angle in the robot frame. LEDs off (black) make no
// blob; the robot's own LEDs are not seen; with check_occlusions a body, box or cylinder between the camera
// and an LED hides that LED, so an emitter's own body hides the LEDs on its far side. Only LEDs below the
// camera can be seen (the mirror looks down): eye-bots in flight are not.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "world/sensors/obstacles.hpp"

namespace swarm::world {

// A foot-bot's ring of 12 RGB LEDs (ARGoS footbot_entity: radius body + 0.005 m, 0.085 m above the floor,
// LED i at 15 + 30 i degrees counter-clockwise from the heading).
struct LedRingParams {
  double radius = 0.09;           // m
  double elevation = 0.085;       // m above the floor
  double first_angle = 3.14159265358979323846 / 12;  // rad, LED 0
  double spacing = 3.14159265358979323846 / 6;       // rad between LEDs
};

LedRingParams default_led_ring();
// Position of LED `led` (0..11) of a robot at (position, yaw), in the world frame (x, y).
Eigen::Vector2d led_position(const LedRingParams& ring, const Eigen::Vector2d& position, double yaw, int led);

struct OmnidirectionalCameraParams {
  double range = 0.56;            // m, horizontal, from the robot's centre to the LED
  bool check_occlusions = true;
  double elevation = 0.288699733; // m, the camera above the floor (ARGoS's foot-bot)
};

OmnidirectionalCameraParams default_omnidirectional_camera();

constexpr std::size_t kMaxBlobs = 64;  // blobs per reading; the nearest are kept

struct Blob {
  std::uint8_t r = 0, g = 0, b = 0;
  double distance = 0;  // m, horizontal, from the robot's centre
  double angle = 0;     // rad, robot frame, counter-clockwise from the heading, (-pi, pi]
  std::int32_t robot = -1;  // whose LED (for tests and ordering; not on the wire)
  int led = 0;
};

// A robot whose LEDs a camera may see.
struct LedEmitter {
  Eigen::Vector2d position{0, 0};
  double yaw = 0;
  std::array<std::uint8_t, 36> rgb{};  // 12 LEDs x (r, g, b)
  std::int32_t owner = -1;             // robot index; also its body's owner in the ObstacleSet
};

// Emitters hashed by position into square cells, so a camera looks at the few cells within its range.
class EmitterGrid {
 public:
  // cell: cell edge, m; about the longest camera range.
  void build(const std::vector<LedEmitter>& emitters, double cell);
  // Calls visit(index into the emitters) for every emitter that may lie within `reach` of `center`.
  template <typename Visit>
  void query(const Eigen::Vector2d& center, double reach, Visit&& visit) const;

 private:
  double cell_ = 1;
  Eigen::Vector2d origin_{0, 0};
  int width_ = 0, height_ = 0;
  std::vector<std::int32_t> start_;  // CSR: emitters of cell c are items_[start_[c] .. start_[c + 1])
  std::vector<std::int32_t> items_;
};

// The camera's blobs for robot `self` at (position, yaw), from the candidate emitters (any superset of those
// in range, in any order). Sorted by distance, then robot, then LED, and cut at kMaxBlobs. `occluders` is
// used only with check_occlusions.
void sense_omnidirectional_camera(const OmnidirectionalCameraParams& camera, const LedRingParams& ring,
                                  const Eigen::Vector2d& position, double yaw, std::int32_t self,
                                  const std::vector<const LedEmitter*>& candidates, const ObstacleSet& occluders,
                                  std::vector<Blob>& blobs);

template <typename Visit>
void EmitterGrid::query(const Eigen::Vector2d& center, double reach, Visit&& visit) const {
  if (width_ == 0) return;
  const auto clamp_cell = [](double v, int n) {
    if (!(v > 0)) return 0;
    if (v >= n - 1) return n - 1;
    return static_cast<int>(v);
  };
  const int x0 = clamp_cell((center.x() - reach - origin_.x()) / cell_, width_);
  const int x1 = clamp_cell((center.x() + reach - origin_.x()) / cell_, width_);
  const int y0 = clamp_cell((center.y() - reach - origin_.y()) / cell_, height_);
  const int y1 = clamp_cell((center.y() + reach - origin_.y()) / cell_, height_);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::size_t c = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
      for (std::int32_t k = start_[c]; k < start_[c + 1]; ++k) visit(items_[static_cast<std::size_t>(k)]);
    }
  }
}

}  // namespace swarm::world
