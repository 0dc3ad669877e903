#pragma once
// Formation metrics, computed from positions only (the trajectories in poses.csv), so they judge what the
// robots did, not what the controllers believed.
#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace swarm::orchestrator {

struct LineMetrics {
  std::size_t robots = 0;
  double rms_distance = 0;        // m, RMS distance of the robots to their best-fit (total least squares) line
  double mean_spacing = 0;        // m, between neighbours sorted along the line
  double max_spacing_error = 0;   // max |spacing - d0| / d0 over neighbour pairs
};

// Needs at least two points.
LineMetrics line_metrics(const std::vector<Eigen::Vector2d>& points, double d0);

struct CircleMetrics {
  std::size_t robots = 0;
  double mean_radius = 0;         // m, about `center`
  double radius_spread = 0;       // (max - min) / mean radius
  double max_gap_error = 0;       // rad, max |angular gap - 2 pi / n| between neighbours around the circle
  double mean_altitude = 0;       // m
  double max_altitude_error = 0;  // m, max |z - target_altitude|
};

CircleMetrics circle_metrics(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector2d& center,
                             double target_altitude);

// Mean angular speed (rad/s, counter-clockwise positive) of points about `center` between two snapshots
// `dt` apart, each angle change wrapped to (-pi, pi].
double mean_angular_speed(const std::vector<Eigen::Vector3d>& before, const std::vector<Eigen::Vector3d>& after,
                          const Eigen::Vector2d& center, double dt);

// A lattice judged by its links: every pair of robots closer than `link_factor` * d0 is a link (1.2 d0 sits
// between a hexagonal lattice's first neighbours at d0 and its second neighbours at sqrt(3) d0, with room for
// 20% stretch). A robot with fewer than two links is loose: a lattice interior has six, an edge at least two.
struct LatticeMetrics {
  std::size_t robots = 0;
  std::size_t links = 0;
  double mean_link_error = 0;       // mean |link - d0| / d0 over links; 1 when there is no link at all
  double max_link_error = 0;        // max |link - d0| / d0 over links; 1 when there is no link at all
  double well_linked_fraction = 0;  // fraction of robots with >= 2 links
};

inline constexpr double kLatticeLinkFactor = 1.2;

// Needs at least two points.
LatticeMetrics lattice_metrics(const std::vector<Eigen::Vector2d>& points, double d0,
                               double link_factor = kLatticeLinkFactor);

// Leader following, the mesh's second case: every follower links to its nearest and second-nearest robot, the
// leader to no one. Judged from positions alone, so the links are the geometric nearest two, which is what the
// followers' controller picks when no robot is hidden.
struct LeaderMetrics {
  std::size_t robots = 0;           // the leader included, when it is among the points
  double mean_link_error = 0;       // mean |link - d0| / d0 over the followers' links
  double max_link_error = 0;        // max |link - d0| / d0 over the followers' links
  // Fraction of followers outside the leader's cluster (robots joined by pairs closer than link_factor d0, as
  // the lattice's links): followers that formed up among themselves and stay behind. Not the followers' own
  // nearest-two links: in a formed group the distances to several neighbours tie near d0, and which two are
  // "nearest" flickers from tick to tick, so chains of them break and close by rounding. 1 when the leader is
  // not among the points.
  double detached_fraction = 0;
};

// `leader` indexes `points`, or is none when the leader is dead or absent. Needs at least two points.
LeaderMetrics leader_metrics(const std::vector<Eigen::Vector2d>& points, std::optional<std::size_t> leader,
                             double d0, double link_factor = kLatticeLinkFactor);

// Every pair (i, j), i < j, of points closer than `distance` to each other, sorted. A uniform grid of cells
// `distance` wide keeps it linear in the number of points for spread-out swarms.
std::vector<std::pair<std::size_t, std::size_t>> close_pairs(const std::vector<Eigen::Vector2d>& points,
                                                              double distance);

}  // namespace swarm::orchestrator
