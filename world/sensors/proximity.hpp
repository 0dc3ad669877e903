#pragma once
// Foot-bot IR proximity ring: 24 sensors evenly spaced around the body, each a ray from the body surface
// outwards. ARGoS semantics: value 0 when nothing is within range, else a response that grows to 1 as the
// obstacle touches the body.
#include <array>

#include "world/sensors/obstacles.hpp"

namespace swarm::world {

struct ProximityParams {
  int count = 24;             // sensors
  double body_radius = 0.085; // m, rays start on the body surface
  double range = 0.1;         // m, beyond the body surface
  double height = 0.05;       // m above the floor at which the rays are cast
  double first_angle = 7.5 * 3.14159265358979323846 / 180.0;  // rad, sensor 0, then every 2 pi / count
};

ProximityParams default_proximity();

// Response curve for an obstacle at `distance` (m from the body surface, in [0, range]). Documented in the .cpp.
double proximity_response(const ProximityParams& params, double distance);

struct ProximityScan {
  std::array<double, 24> value{};
  std::array<double, 24> angle{};
};

// The ring's geometry, the same for every robot: computed once (World does it at construction) rather than
// in every reading.
struct ProximityRing {
  ProximityParams params;
  int count = 0;                            // params.count clamped to [0, 24]
  std::array<double, 24> local_angle{};     // first_angle + i 2 pi / count, rad, the direction rays are cast
  std::array<double, 24> angle{};           // the same wrapped to (-pi, pi], as ProximityScan reports it
};

ProximityRing make_proximity_ring(const ProximityParams& params);

// Reads the ring of robot `self` (its own body ignored) at pose (x, y, yaw).
ProximityScan sense_proximity(const ProximityRing& ring, const ObstacleSet& obstacles,
                              const Eigen::Vector2d& position, double yaw, std::int32_t self);
ProximityScan sense_proximity(const ProximityParams& params, const ObstacleSet& obstacles,
                              const Eigen::Vector2d& position, double yaw, std::int32_t self);

}  // namespace swarm::world
