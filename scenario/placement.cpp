#include "scenario/placement.hpp"

#include <algorithm>
#include <cmath>

namespace swarm::scenario::detail {

double body_radius(RobotKind kind) {
  return kind == RobotKind::FootBot ? kFootBotRadius : kEyeBotRadius;
}

double yaw_from_degrees(double degrees) {
  // The remainder is taken in degrees, where it is exact, so 90 and 450 give the same radians.
  return std::remainder(degrees, 360.0) * (kPi / 180.0);
}

double PlacementRng::uniform01() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double PlacementRng::uniform(double lo, double hi) {
  const double u = uniform01();
  return lo == hi ? lo : lo + (hi - lo) * u;
}

double PlacementRng::gaussian(double mean, double std_dev) {
  const double u1 = 1.0 - uniform01();  // (0, 1]: log(u1) is finite
  const double u2 = uniform01();
  return mean + std_dev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

Eigen::Vector3d Vector3Distribution::sample(PlacementRng& rng) const {
  Eigen::Vector3d value = first;
  for (int i = 0; i < 3; ++i) {
    switch (method) {
      case Method::Constant: break;
      case Method::Uniform: value[i] = rng.uniform(first[i], second[i]); break;
      case Method::Gaussian: value[i] = rng.gaussian(first[i], second[i]); break;
    }
  }
  return value;
}

std::int64_t Occupancy::cell_key(double cell, const Eigen::Vector3d& position, int dx, int dy) const {
  // Only called for positions already inside the arena, so the cell indices are small.
  const auto ix = static_cast<std::int64_t>(std::floor((position.x() - arena_.center.x()) / cell)) + dx;
  const auto iy = static_cast<std::int64_t>(std::floor((position.y() - arena_.center.y()) / cell)) + dy;
  // Shifted as unsigned: a left shift of a negative signed value is undefined in C++17.
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(ix) << 32) ^ static_cast<std::uint32_t>(iy));
}

Obstruction Occupancy::check(const RobotDef& robot) const {
  const double radius = body_radius(robot.kind);
  const Eigen::Vector3d offset = robot.position - arena_.center;
  if (std::abs(offset.x()) + radius > arena_.size.x() / 2 || std::abs(offset.y()) + radius > arena_.size.y() / 2 ||
      std::abs(offset.z()) > arena_.size.z() / 2 || robot.position.z() < 0) {
    return {Obstruction::Kind::OutsideArena, 0};
  }

  for (std::size_t b = 0; b < arena_.boxes.size(); ++b) {
    const BoxDef& box = arena_.boxes[b];
    if (robot.position.z() >= box.position.z() + box.size.z()) continue;  // flying over it
    // Circle against the box footprint: rotate into the box frame, clamp to the half extents.
    const double c = std::cos(box.yaw);
    const double s = std::sin(box.yaw);
    const double dx = robot.position.x() - box.position.x();
    const double dy = robot.position.y() - box.position.y();
    const double local_x = c * dx + s * dy;
    const double local_y = -s * dx + c * dy;
    const double nearest_x = std::clamp(local_x, -box.size.x() / 2, box.size.x() / 2);
    const double nearest_y = std::clamp(local_y, -box.size.y() / 2, box.size.y() / 2);
    if (std::hypot(local_x - nearest_x, local_y - nearest_y) < radius) return {Obstruction::Kind::Box, b};
  }

  for (std::size_t c = 0; c < arena_.cylinders.size(); ++c) {
    const CylinderDef& cylinder = arena_.cylinders[c];
    if (robot.position.z() >= cylinder.position.z() + cylinder.height) continue;
    const Eigen::Vector2d gap = (robot.position - cylinder.position).head<2>();
    if (gap.norm() < radius + cylinder.radius) return {Obstruction::Kind::Cylinder, c};
  }

  const Layer& layer = layers_[layer_of(robot.kind)];
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      const auto found = layer.cells.find(cell_key(layer.cell, robot.position, dx, dy));
      if (found == layer.cells.end()) continue;
      for (std::size_t index : found->second) {
        const RobotDef& other = placed_[index];
        const Eigen::Vector2d gap = (robot.position - other.position).head<2>();
        if (gap.norm() < radius + body_radius(other.kind)) return {Obstruction::Kind::Robot, index};
      }
    }
  }
  return {};
}

void Occupancy::add(const RobotDef& robot) {
  Layer& layer = layers_[layer_of(robot.kind)];
  layer.cells[cell_key(layer.cell, robot.position, 0, 0)].push_back(placed_.size());
  placed_.push_back(robot);
}

}  // namespace swarm::scenario::detail
