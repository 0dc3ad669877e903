#include "world/sensors/proximity.hpp"

#include <algorithm>
#include <cmath>

namespace swarm::world {
namespace {

// The response curve ARGoS calibrated on the real foot-bot IR sensors (its foot-bot proximity default
// sensor), for distances from the body surface in metres with a 0.1 m range:
//   value(d) = 1                               for d <  d_knee = 0.009889556 m
//   value(d) = 0.0100527 / (d + 0.000163144)   otherwise
// Continuous at d_knee (value 1), monotone decreasing, value(0.1 m) = 0.100363; 0 when nothing is in range.
// For another range the distance is rescaled, d' = d * 0.1 / range, so the curve keeps its shape.
constexpr double kCalibratedRange = 0.1;
constexpr double kKnee = 0.009889556;
constexpr double kNumerator = 0.0100527;
constexpr double kOffset = 0.000163144;

double wrap_angle(double angle) {
  angle = std::remainder(angle, 2 * M_PI);
  return angle <= -M_PI ? angle + 2 * M_PI : angle;
}

}  // namespace

ProximityParams default_proximity() { return ProximityParams{}; }

double proximity_response(const ProximityParams& params, double distance) {
  if (!(distance <= params.range)) return 0;  // beyond range (or NaN): nothing seen
  const double scaled = std::max(0.0, distance) * kCalibratedRange / params.range;
  if (scaled < kKnee) return 1;
  return std::min(1.0, kNumerator / (scaled + kOffset));
}

ProximityRing make_proximity_ring(const ProximityParams& params) {
  ProximityRing ring;
  ring.params = params;
  ring.count = std::clamp(params.count, 0, static_cast<int>(ring.angle.size()));
  for (int i = 0; i < ring.count; ++i) {
    // Sensor i points at first_angle + i 2 pi / count, counter-clockwise from the heading (robot frame).
    const double local_angle = params.first_angle + i * 2 * M_PI / ring.count;
    ring.local_angle[static_cast<std::size_t>(i)] = local_angle;
    ring.angle[static_cast<std::size_t>(i)] = wrap_angle(local_angle);
  }
  return ring;
}

ProximityScan sense_proximity(const ProximityRing& ring, const ObstacleSet& obstacles,
                              const Eigen::Vector2d& position, double yaw, std::int32_t self) {
  const ProximityParams& params = ring.params;
  ProximityScan scan;
  scan.angle = ring.angle;
  // Every ray runs from the body surface to `range` beyond it, so it stays within `reach` of the centre:
  // the shapes it can hit are gathered once for the 24 rays. Most robots have nothing that close, and then
  // every reading is 0 without casting a ray (the same values the rays would give: they all miss).
  const double reach = std::abs(params.body_radius) + std::max(0.0, params.range);
  const NearbyObstacles nearby = obstacles.nearby(position, reach, params.height, self);
  if (nearby.empty()) return scan;
  for (int i = 0; i < ring.count; ++i) {
    const double local_angle = ring.local_angle[static_cast<std::size_t>(i)];
    const Eigen::Vector2d direction(std::cos(yaw + local_angle), std::sin(yaw + local_angle));
    const Eigen::Vector2d origin = position + params.body_radius * direction;
    const RayHit hit = nearby.raycast_2d(origin, direction, params.range);
    scan.value[static_cast<std::size_t>(i)] = hit.hit ? proximity_response(params, hit.distance) : 0.0;
  }
  return scan;
}

ProximityScan sense_proximity(const ProximityParams& params, const ObstacleSet& obstacles,
                              const Eigen::Vector2d& position, double yaw, std::int32_t self) {
  return sense_proximity(make_proximity_ring(params), obstacles, position, yaw, self);
}

}  // namespace swarm::world
