// Tests of scenario/placement.cpp: the randomness and geometry behind <distribute>, pinned so that placements are
// the same on every machine and standard library.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scenario/placement.hpp"

namespace swarm::scenario::detail {
namespace {

TEST(ScenarioPlacement, UniformUsesTheTop53BitsOfOneEngineOutput) {
  std::mt19937_64 engine(124);
  PlacementRng rng(124);
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t raw = engine();
    EXPECT_EQ(rng.uniform01(), static_cast<double>(raw >> 11) / 9007199254740992.0);  // 2^53
  }
  // std::mt19937_64 is specified by the standard: its 10000th output from the default seed is fixed.
  std::mt19937_64 reference;
  reference.discard(9999);
  EXPECT_EQ(reference(), 9981545732273789042ull);
}

TEST(ScenarioPlacement, UniformPinnedValuesForSeed124) {
  PlacementRng rng(124);
  // Exact: the 53-bit draw and one multiply-add are correctly rounded everywhere.
  const double first = rng.uniform(-2.5, 2.5);
  const double second = rng.uniform(-2.5, 2.5);
  EXPECT_EQ(first, 1.5625656798280536);    // the thesis' fb0 x
  EXPECT_EQ(second, -2.1467290862815345);  // and y
}

TEST(ScenarioPlacement, DegenerateUniformConsumesOneDraw) {
  PlacementRng a(7);
  PlacementRng b(7);
  EXPECT_EQ(a.uniform(3.0, 3.0), 3.0);
  b.uniform01();
  EXPECT_EQ(a.uniform01(), b.uniform01());
}

TEST(ScenarioPlacement, UniformAndGaussianHaveTheirMoments) {
  PlacementRng rng(1);
  const int n = 200000;
  double sum = 0, sum_sq = 0, g_sum = 0, g_sum_sq = 0;
  double lowest = 1, highest = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform01();
    lowest = std::min(lowest, u);
    highest = std::max(highest, u);
    sum += u;
    sum_sq += u * u;
    const double g = rng.gaussian(2.0, 0.5);
    ASSERT_TRUE(std::isfinite(g));
    g_sum += g;
    g_sum_sq += g * g;
  }
  EXPECT_GE(lowest, 0.0);
  EXPECT_LT(highest, 1.0);
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  EXPECT_NEAR(sum_sq / n - (sum / n) * (sum / n), 1.0 / 12, 0.002);
  const double mean = g_sum / n;
  EXPECT_NEAR(mean, 2.0, 0.01);
  EXPECT_NEAR(std::sqrt(g_sum_sq / n - mean * mean), 0.5, 0.01);
}

TEST(ScenarioPlacement, DistributionDrawsComponentsInOrder) {
  Vector3Distribution constant;
  constant.first = {1, 2, 3};
  PlacementRng rng(3);
  PlacementRng untouched(3);
  EXPECT_EQ(constant.sample(rng), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(rng.uniform01(), untouched.uniform01());  // a constant draws nothing

  Vector3Distribution uniform;
  uniform.method = Vector3Distribution::Method::Uniform;
  uniform.first = {0, 10, 5};
  uniform.second = {1, 20, 5};
  PlacementRng a(9);
  PlacementRng b(9);
  const Eigen::Vector3d v = uniform.sample(a);
  EXPECT_EQ(v.x(), b.uniform(0, 1));
  EXPECT_EQ(v.y(), b.uniform(10, 20));
  EXPECT_EQ(v.z(), b.uniform(5, 5));
  EXPECT_EQ(a.uniform01(), b.uniform01());
}

TEST(ScenarioPlacement, YawFromDegreesIsNormalised) {
  EXPECT_DOUBLE_EQ(yaw_from_degrees(0), 0.0);
  EXPECT_DOUBLE_EQ(yaw_from_degrees(90), kPi / 2);
  EXPECT_DOUBLE_EQ(yaw_from_degrees(450), kPi / 2);
  EXPECT_DOUBLE_EQ(yaw_from_degrees(270), -kPi / 2);
  EXPECT_DOUBLE_EQ(yaw_from_degrees(-90), -kPi / 2);
  EXPECT_DOUBLE_EQ(std::abs(yaw_from_degrees(180)), kPi);
  EXPECT_DOUBLE_EQ(yaw_from_degrees(360), 0.0);
}

RobotDef robot_at(RobotKind kind, double x, double y, double z = 0, const char* id = "r") {
  RobotDef robot;
  robot.id = id;
  robot.kind = kind;
  robot.position = {x, y, z};
  return robot;
}

TEST(ScenarioPlacement, OccupancyChecksArenaBoxesAndLayers) {
  ArenaDef arena;
  arena.size = {2, 2, 2};
  arena.center = {1, 0, 0.5};  // x in [0, 2], y in [-1, 1], z in [-0.5, 1.5]
  BoxDef wall;
  wall.id = "wall";
  wall.position = {1, 0.5, 0};
  wall.size = {1, 0.1, 0.5};
  wall.yaw = kPi / 2;  // runs along y: x in [0.95, 1.05], y in [0, 1]
  arena.boxes.push_back(wall);
  Occupancy occupancy(arena);

  using Kind = Obstruction::Kind;
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 0.085, 0)).kind, Kind::None);  // touching the wall
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 0.08, 0)).kind, Kind::OutsideArena);
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::EyeBot, 0.3, 0, 1.6)).kind, Kind::OutsideArena);
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::EyeBot, 0.3, 0, -0.1)).kind, Kind::OutsideArena);

  const Obstruction hit = occupancy.check(robot_at(RobotKind::FootBot, 0.9, 0.5));
  EXPECT_EQ(hit.kind, Kind::Box);
  EXPECT_EQ(hit.index, 0u);
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 0.86, 0.5)).kind, Kind::None);     // 0.09 from the face
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 1.0, -0.1)).kind, Kind::None);     // past its end
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::EyeBot, 1.0, 0.5, 0.5)).kind, Kind::None);  // above its top

  occupancy.add(robot_at(RobotKind::FootBot, 0.5, -0.5, 0, "a"));
  const Obstruction near = occupancy.check(robot_at(RobotKind::FootBot, 0.6, -0.5));
  EXPECT_EQ(near.kind, Kind::Robot);
  EXPECT_EQ(occupancy.placed(near.index).id, "a");
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 0.5 + 0.17, -0.5)).kind, Kind::None);  // touching
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::EyeBot, 0.5, -0.5)).kind, Kind::None);          // other layer

  occupancy.add(robot_at(RobotKind::EyeBot, 1.5, -0.5, 0, "e"));
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::EyeBot, 1.5, -0.01)).kind, Kind::Robot);  // 0.49 < 0.5
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::EyeBot, 1.5, 0.0)).kind, Kind::None);     // 0.5, touching
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 1.5, -0.5)).kind, Kind::None);
}

TEST(ScenarioPlacement, OccupancyFindsNeighboursAcrossGridCells) {
  ArenaDef arena;
  arena.size = {10, 10, 2};
  Occupancy occupancy(arena);
  // Cells are one diameter (0.17 m) wide; a neighbour just across a cell corner is still found.
  occupancy.add(robot_at(RobotKind::FootBot, 0.169, 0.169, 0, "corner"));
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 0.171, 0.171)).kind, Obstruction::Kind::Robot);
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 0.0, 0.0)).kind, Obstruction::Kind::None);     // 0.239 away
  EXPECT_EQ(occupancy.check(robot_at(RobotKind::FootBot, 0.05, 0.05)).kind, Obstruction::Kind::Robot);  // 0.168
}

}  // namespace
}  // namespace swarm::scenario::detail
