// Formation metrics against hand-computed layouts.
#include "orchestrator/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swarm::orchestrator {
namespace {

TEST(LineMetrics, PerfectLineHasZeroErrors) {
  // Four robots on y = x, 1 m apart: (0,0), (0.7071,0.7071), ...
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 4; ++i) points.emplace_back(i / std::sqrt(2.0), i / std::sqrt(2.0));
  const LineMetrics m = line_metrics(points, 1.0);
  EXPECT_EQ(m.robots, 4u);
  EXPECT_NEAR(m.rms_distance, 0.0, 1e-12);
  EXPECT_NEAR(m.mean_spacing, 1.0, 1e-12);
  EXPECT_NEAR(m.max_spacing_error, 0.0, 1e-12);
}

TEST(LineMetrics, OffsetsAndSpacingErrorsByHand) {
  // x = 0, 1, 2.2, 3; y = +0.1, -0.1, +0.1, -0.1. Mean y = 0; the best-fit line is close to y = 0 but tilted
  // slightly by the alternating offsets; with these points the principal axis is exactly along x only if the
  // x-y covariance is 0: sum (x - 1.55)(y) = (-1.55)(0.1) + (-0.55)(-0.1) + (0.65)(0.1) + (1.45)(-0.1) = -0.18,
  // so compare against the total least squares residual computed from the 2x2 scatter by hand:
  // Sxx = 1.55^2 + 0.55^2 + 0.65^2 + 1.45^2 = 2.4025 + 0.3025 + 0.4225 + 2.1025 = 5.23, Syy = 4 * 0.01 = 0.04,
  // Sxy = -0.18. Smallest eigenvalue = (Sxx + Syy)/2 - sqrt(((Sxx - Syy)/2)^2 + Sxy^2)
  //     = 2.635 - sqrt(2.595^2 + 0.0324) = 2.635 - 2.6012353... = 0.0337647..., rms = sqrt(0.0337647 / 4) = 0.091876
  std::vector<Eigen::Vector2d> points = {{0, 0.1}, {1, -0.1}, {2.2, 0.1}, {3, -0.1}};
  const LineMetrics m = line_metrics(points, 1.0);
  const double lambda = 2.635 - std::sqrt(2.595 * 2.595 + 0.0324);
  EXPECT_NEAR(m.rms_distance, 0.091876, 1e-6);
  EXPECT_NEAR(m.rms_distance, std::sqrt(lambda / 4), 1e-9);
  // Spacings along the (almost x) axis are about 1, 1.2, 0.8: the worst is 20% off d0.
  EXPECT_NEAR(m.max_spacing_error, 0.2, 0.02);
  EXPECT_NEAR(m.mean_spacing, 1.0, 0.01);
}

TEST(LineMetrics, NeedsTwoRobots) {
  EXPECT_THROW(line_metrics({{0, 0}}, 1.0), std::invalid_argument);
}

TEST(CircleMetrics, SquareOnCircleIsPerfect) {
  std::vector<Eigen::Vector3d> points = {{1.5, 0, 3}, {0, 1.5, 3}, {-1.5, 0, 3}, {0, -1.5, 3}};
  const CircleMetrics m = circle_metrics(points, {0, 0}, 3.0);
  EXPECT_NEAR(m.mean_radius, 1.5, 1e-12);
  EXPECT_NEAR(m.radius_spread, 0.0, 1e-12);
  EXPECT_NEAR(m.max_gap_error, 0.0, 1e-12);
  EXPECT_NEAR(m.max_altitude_error, 0.0, 1e-12);
}

TEST(CircleMetrics, UnequalGapsAndRadii) {
  // Angles 0, 80, 180, 270 degrees: gaps 80, 100, 90, 90 -> worst error 10 degrees.
  // Radii 1, 1, 1.1, 0.9 -> mean 1, spread 0.2. Altitudes 3, 3.05, 2.9, 3 -> worst error 0.1.
  auto at = [](double deg, double r, double z) {
    const double a = deg * M_PI / 180;
    return Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z);
  };
  std::vector<Eigen::Vector3d> points = {at(0, 1, 3), at(80, 1, 3.05), at(180, 1.1, 2.9), at(270, 0.9, 3)};
  const CircleMetrics m = circle_metrics(points, {0, 0}, 3.0);
  EXPECT_NEAR(m.mean_radius, 1.0, 1e-12);
  EXPECT_NEAR(m.radius_spread, 0.2, 1e-12);
  EXPECT_NEAR(m.max_gap_error * 180 / M_PI, 10.0, 1e-9);
  EXPECT_NEAR(m.max_altitude_error, 0.1, 1e-12);
}

TEST(AngularSpeed, WrapsAcrossPi) {
  // From 170 to -170 degrees in 1 s is +20 deg/s, not -340.
  auto at = [](double deg) { return Eigen::Vector3d(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180), 0); };
  EXPECT_NEAR(mean_angular_speed({at(170)}, {at(-170)}, {0, 0}, 1.0), 20 * M_PI / 180, 1e-12);
  EXPECT_NEAR(mean_angular_speed({at(10), at(100)}, {at(0), at(90)}, {0, 0}, 2.0), -5 * M_PI / 180, 1e-12);
}

TEST(LatticeMetrics, EquilateralTriangleAndALooseRobot) {
  // Triangle of side 1 (three links, each robot with two), plus a robot 5 m away with none.
  std::vector<Eigen::Vector2d> points = {{0, 0}, {1, 0}, {0.5, std::sqrt(3.0) / 2}, {5, 5}};
  const LatticeMetrics m = lattice_metrics(points, 1.0);
  EXPECT_EQ(m.robots, 4u);
  EXPECT_EQ(m.links, 3u);
  EXPECT_NEAR(m.mean_link_error, 0.0, 1e-12);
  EXPECT_NEAR(m.max_link_error, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.well_linked_fraction, 0.75);
}

TEST(LatticeMetrics, LinkErrorsAndTheLinkCutoff) {
  // A row at 1.1 and 0.9 spacing: links of error 0.1 and 0.1; the pair 2.0 apart is no link (> 1.2 d0).
  // A third gap of 1.25 is beyond 1.2 d0 too, so the last robot is loose.
  std::vector<Eigen::Vector2d> points = {{0, 0}, {1.1, 0}, {2.0, 0}, {3.25, 0}};
  const LatticeMetrics m = lattice_metrics(points, 1.0);
  EXPECT_EQ(m.links, 2u);
  EXPECT_NEAR(m.mean_link_error, 0.1, 1e-12);
  EXPECT_NEAR(m.max_link_error, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(m.well_linked_fraction, 0.25);  // only the robot at 1.1 has two links
  // d0 = 2: links below 2.4 m; every neighbour pair and (0, 2.0) qualify.
  const LatticeMetrics wide = lattice_metrics(points, 2.0);
  EXPECT_EQ(wide.links, 5u);  // (0,1) 1.1, (0,2) 2.0, (1,2) 0.9, (1,3) 2.15, (2,3) 1.25
}

TEST(LatticeMetrics, NoLinkIsFullError) {
  const LatticeMetrics m = lattice_metrics({{0, 0}, {10, 0}}, 1.0);
  EXPECT_EQ(m.links, 0u);
  EXPECT_DOUBLE_EQ(m.mean_link_error, 1.0);
  EXPECT_DOUBLE_EQ(m.well_linked_fraction, 0.0);
  EXPECT_THROW(lattice_metrics({{0, 0}}, 1.0), std::invalid_argument);
}

TEST(LeaderMetrics, NearestTwoLinksOfEveryFollower) {
  // Leader L at the origin; followers A (1.1, 0), B (0.5, 0.9), C (1.6, 0.9). Distances: L-A 1.1, L-B 1.0296,
  // A-B 1.0817, A-C 1.0296, B-C 1.1, L-C 1.8358. A links to C (1.0296) and B (1.0817); B to L (1.0296) and A
  // (1.0817); C to A (1.0296) and B (1.1). The leader links to no one.
  const std::vector<Eigen::Vector2d> points = {{0, 0}, {1.1, 0}, {0.5, 0.9}, {1.6, 0.9}};
  const LeaderMetrics m = leader_metrics(points, 0, 1.0);
  const double lb = std::hypot(0.5, 0.9), ab = std::hypot(0.6, 0.9);
  EXPECT_EQ(m.robots, 4u);
  EXPECT_NEAR(m.max_link_error, 0.1, 1e-12);  // C-B
  EXPECT_NEAR(m.mean_link_error, ((lb - 1) + (ab - 1) + (lb - 1) + (ab - 1) + (lb - 1) + 0.1) / 6, 1e-12);
  EXPECT_DOUBLE_EQ(m.detached_fraction, 0.0);  // every pair but L-C is closer than 1.2 m
}

TEST(LeaderMetrics, FollowersOutsideTheLeadersClusterAreDetached) {
  // A unit triangle of followers 20 m from a leader with one follower F next to it: F is in the leader's
  // cluster, the triangle is not (though F's second-nearest robot is in it, 19 m away).
  const double h = std::sqrt(3.0) / 2;
  const std::vector<Eigen::Vector2d> points = {{0, 0}, {1, 0}, {20, 0}, {21, 0}, {20.5, h}};
  const LeaderMetrics m = leader_metrics(points, 0, 1.0);
  EXPECT_DOUBLE_EQ(m.detached_fraction, 3.0 / 4.0);
  EXPECT_NEAR(m.max_link_error, 18.0, 1e-12);       // F's second link, 19 m
  // Without the leader (dead), every follower counts as detached.
  const LeaderMetrics headless = leader_metrics(points, std::nullopt, 1.0);
  EXPECT_DOUBLE_EQ(headless.detached_fraction, 1.0);
  EXPECT_THROW(leader_metrics({{0, 0}}, 0, 1.0), std::invalid_argument);
  EXPECT_THROW(leader_metrics(points, 5, 1.0), std::invalid_argument);
}

TEST(ClosePairs, MatchesBruteForceAcrossCellsAndNegativeCoordinates) {
  std::vector<Eigen::Vector2d> points;
  // A deterministic scatter (a linear congruential generator) over [-3, 3)^2, plus a pair straddling the cell
  // border at 0.
  std::uint64_t state = 12345;
  const auto uniform = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;  // [0, 1)
  };
  for (int i = 0; i < 200; ++i) points.emplace_back(6 * uniform() - 3, 6 * uniform() - 3);
  points.emplace_back(-0.001, 0.0);
  points.emplace_back(0.001, 0.0);
  const double distance = 0.5;
  std::vector<std::pair<std::size_t, std::size_t>> brute;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      if ((points[i] - points[j]).norm() < distance) brute.emplace_back(i, j);
    }
  }
  ASSERT_GT(brute.size(), 100u);
  EXPECT_EQ(close_pairs(points, distance), brute);
  EXPECT_THROW(close_pairs(points, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace swarm::orchestrator
