#include "world/sensors/omnidirectional_camera.hpp"

#include <algorithm>
#include <cmath>

namespace swarm::world {
namespace {
constexpr double kPi = 3.14159265358979323846;

double wrap_angle(double angle) {
  const double wrapped = std::remainder(angle, 2 * kPi);  // [-pi, pi]
  return wrapped == -kPi ? kPi : wrapped;
}
}  // namespace

LedRingParams default_led_ring() { return LedRingParams{}; }
OmnidirectionalCameraParams default_omnidirectional_camera() { return OmnidirectionalCameraParams{}; }

Eigen::Vector2d led_position(const LedRingParams& ring, const Eigen::Vector2d& position, double yaw, int led) {
  const double angle = yaw + ring.first_angle + ring.spacing * led;
  return position + ring.radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
}

void EmitterGrid::build(const std::vector<LedEmitter>& emitters, double cell) {
  width_ = height_ = 0;
  start_.clear();
  items_.clear();
  if (emitters.empty()) return;
  Eigen::Vector2d lo = emitters.front().position, hi = lo;
  for (const LedEmitter& e : emitters) {
    lo = lo.cwiseMin(e.position);
    hi = hi.cwiseMax(e.position);
  }
  // Keep the grid at most a few cells per emitter, whatever the spread.
  cell_ = std::max(cell, 1e-3);
  const double limit = 4.0 * static_cast<double>(emitters.size()) + 16;
  while (((hi.x() - lo.x()) / cell_ + 1) * ((hi.y() - lo.y()) / cell_ + 1) > limit) cell_ *= 2;
  origin_ = lo;
  width_ = static_cast<int>((hi.x() - lo.x()) / cell_) + 1;
  height_ = static_cast<int>((hi.y() - lo.y()) / cell_) + 1;
  const std::size_t cells = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  std::vector<std::size_t> cell_of(emitters.size());
  start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < emitters.size(); ++i) {
    const int x = std::min(width_ - 1, static_cast<int>((emitters[i].position.x() - lo.x()) / cell_));
    const int y = std::min(height_ - 1, static_cast<int>((emitters[i].position.y() - lo.y()) / cell_));
    cell_of[i] = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
    ++start_[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  items_.resize(emitters.size());
  std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < emitters.size(); ++i) {
    items_[static_cast<std::size_t>(fill[cell_of[i]]++)] = static_cast<std::int32_t>(i);
  }
}

void sense_omnidirectional_camera(const OmnidirectionalCameraParams& camera, const LedRingParams& ring,
                                  const Eigen::Vector2d& position, double yaw, std::int32_t self,
                                  const std::vector<const LedEmitter*>& candidates, const ObstacleSet& occluders,
                                  std::vector<Blob>& blobs) {
  blobs.clear();
  const double range_squared = camera.range * camera.range;
  const Eigen::Vector3d eye(position.x(), position.y(), camera.elevation);
  for (const LedEmitter* emitter : candidates) {
    if (emitter->owner == self) continue;
    // No LED of this robot is in range when its centre is farther than range + ring radius.
    const double reach = camera.range + ring.radius;
    if ((emitter->position - position).squaredNorm() > reach * reach) continue;
    for (int led = 0; led < 12; ++led) {
      const std::uint8_t r = emitter->rgb[3 * led], g = emitter->rgb[3 * led + 1], b = emitter->rgb[3 * led + 2];
      if (r == 0 && g == 0 && b == 0) continue;  // off: nothing to see
      const Eigen::Vector2d at = led_position(ring, emitter->position, emitter->yaw, led);
      const Eigen::Vector2d offset = at - position;
      const double distance_squared = offset.squaredNorm();
      if (distance_squared > range_squared) continue;
      if (camera.check_occlusions &&
          occluders.segment_blocked(eye, Eigen::Vector3d(at.x(), at.y(), ring.elevation), self, -1)) {
        continue;
      }
      Blob blob;
      blob.r = r;
      blob.g = g;
      blob.b = b;
      blob.distance = std::sqrt(distance_squared);
      blob.angle = wrap_angle(std::atan2(offset.y(), offset.x()) - yaw);
      blob.robot = emitter->owner;
      blob.led = led;
      blobs.push_back(blob);
    }
  }
  auto nearer = [](const Blob& a, const Blob& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    if (a.robot != b.robot) return a.robot < b.robot;
    return a.led < b.led;
  };
  if (blobs.size() > kMaxBlobs) {
    std::nth_element(blobs.begin(), blobs.begin() + kMaxBlobs, blobs.end(), nearer);
    blobs.resize(kMaxBlobs);
  }
  std::sort(blobs.begin(), blobs.end(), nearer);
}

}  // namespace swarm::world
