#include "world/sensors/ground.hpp"

#include <algorithm>
#include <cmath>

#include "world/sensors/positioning.hpp"

namespace swarm::world {

double color_brightness(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  return (0.299 * r + 0.587 * g + 0.114 * b) / 255.0;
}

bool marker_covers(const FloorMarker& marker, const Eigen::Vector2d& p) {
  switch (marker.shape) {
    case FloorMarker::Shape::Circle:
      return (p - marker.center).squaredNorm() <= marker.radius * marker.radius;
    case FloorMarker::Shape::Rectangle: {
      // Into the rectangle's frame: rotate the offset by -yaw.
      const Eigen::Vector2d d = p - marker.center;
      const double c = std::cos(marker.yaw);
      const double s = std::sin(marker.yaw);
      const double local_x = c * d.x() + s * d.y();
      const double local_y = -s * d.x() + c * d.y();
      return std::abs(local_x) <= marker.half_extents.x() && std::abs(local_y) <= marker.half_extents.y();
    }
    case FloorMarker::Shape::Line: {
      // Along the segment (t in [0, length]) and across it (within width / 2): a rectangle with square ends.
      const Eigen::Vector2d axis = marker.to - marker.from;
      const double length = axis.norm();
      if (length == 0) return false;
      const Eigen::Vector2d u = axis / length;
      const Eigen::Vector2d d = p - marker.from;
      const double along = u.dot(d);
      const double across = u.x() * d.y() - u.y() * d.x();
      return along >= 0 && along <= length && std::abs(across) <= marker.width / 2;
    }
  }
  return false;
}

double floor_brightness(const Floor& floor, const Eigen::Vector2d& p) {
  for (auto marker = floor.markers.rbegin(); marker != floor.markers.rend(); ++marker) {
    if (marker_covers(*marker, p)) return marker->brightness;
  }
  return floor.brightness;
}

GroundSensorParams default_ground_sensor() { return GroundSensorParams{}; }

GroundScan sense_ground(const GroundSensorParams& params, const Floor& floor, const Eigen::Vector2d& position,
                        double yaw, std::mt19937_64& rng) {
  GroundScan scan{};
  if (floor.markers.empty() && params.noise_level <= 0) {
    scan.fill(floor.brightness);  // a plain floor: no sensor can read anything else
    return scan;
  }
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector2d& local = params.positions[i];
    const Eigen::Vector2d world = position + Eigen::Vector2d(c * local.x() - s * local.y(), s * local.x() + c * local.y());
    double value = floor.markers.empty() ? floor.brightness : floor_brightness(floor, world);
    if (params.noise_level > 0) {
      value += params.noise_level * (2.0 * portable_uniform(rng) - 1.0);
      value = std::clamp(value, 0.0, 1.0);
    }
    scan[i] = value;
  }
  return scan;
}

}  // namespace swarm::world
