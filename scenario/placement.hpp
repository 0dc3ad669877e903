#pragma once
// Internal to swarm_scenario: the geometry and randomness behind `distribute`. Placement must be identical on
// every machine and standard library, because every process (world, agents, orchestrator) loads the scenario
// itself and must find the robots in the same places. std::mt19937_64 is fully specified by the standard; the
// std:: distributions are not, so uniform and gaussian draws are written here from raw engine outputs.
#include <cstdint>
#include <random>
#include <unordered_map>
#include <vector>

#include "scenario/scenario.hpp"

namespace swarm::scenario::detail {

inline constexpr double kPi = 3.14159265358979323846;
// Body radii, as in DESIGN.md's models. Foot-bots and eye-bots are in different layers (ground and air, as
// ARGoS's dynamics2d and pointmass3d engines) and are never checked against each other.
inline constexpr double kFootBotRadius = 0.085;  // m
inline constexpr double kEyeBotRadius = 0.25;    // m
double body_radius(RobotKind kind);

// Degrees (the file) to radians in [-pi, pi] (the model).
double yaw_from_degrees(double degrees);

class PlacementRng {
 public:
  explicit PlacementRng(std::uint64_t seed) : engine_(seed) {}
  // [0, 1) from the top 53 bits of one engine output: every double it returns is exact.
  double uniform01();
  // lo + (hi - lo) * u; exactly lo when lo == hi (one output is still consumed, so the stream does not depend
  // on which components are degenerate).
  double uniform(double lo, double hi);
  // Box-Muller from two engine outputs, cosine branch only (no cached second value, no hidden state).
  double gaussian(double mean, double std_dev);

 private:
  std::mt19937_64 engine_;
};

// ARGoS's <position>/<orientation> of a <distribute>: method="constant" values, "uniform" min max, "gaussian"
// mean std_dev. Components are drawn in order (x, y, z or yaw, pitch, roll), a constant draws nothing.
struct Vector3Distribution {
  enum class Method { Constant, Uniform, Gaussian };
  Method method = Method::Constant;
  Eigen::Vector3d first{0, 0, 0};   // values, min or mean
  Eigen::Vector3d second{0, 0, 0};  // unused, max or std_dev

  Eigen::Vector3d sample(PlacementRng& rng) const;
};

// What a candidate robot pose runs into, if anything.
struct Obstruction {
  enum class Kind { None, OutsideArena, Box, Cylinder, Robot };
  Kind kind = Kind::None;
  std::size_t index = 0;  // into ArenaDef::boxes or ::cylinders, or into Occupancy's placed robots
};

// The arena, its boxes and the robots placed so far. Robots of a layer are hashed into a grid of cells one
// body diameter wide, so a query looks at 9 cells whatever the swarm size; boxes are few and scanned.
class Occupancy {
 public:
  explicit Occupancy(const ArenaDef& arena) : arena_(arena) {}

  // Outside the arena: the footprint must fit inside the walls, |x - center.x| + radius <= size.x / 2 (and y),
  // and z inside the arena's height and >= 0 (the floor). A box is hit when the footprints overlap and the robot is
  // below its top; a cylinder likewise. Robots overlap when their centres are closer than the sum of their radii. Touching is allowed.
  Obstruction check(const RobotDef& robot) const;
  void add(const RobotDef& robot);
  const RobotDef& placed(std::size_t index) const { return placed_[index]; }

 private:
  struct Layer {
    double cell = 1.0;
    std::unordered_map<std::int64_t, std::vector<std::size_t>> cells;
  };
  static int layer_of(RobotKind kind) { return kind == RobotKind::FootBot ? 0 : 1; }
  std::int64_t cell_key(double cell, const Eigen::Vector3d& position, int dx, int dy) const;

  const ArenaDef& arena_;
  std::vector<RobotDef> placed_;
  Layer layers_[2] = {{2 * kFootBotRadius, {}}, {2 * kEyeBotRadius, {}}};
};

}  // namespace swarm::scenario::detail
