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

}  // namespace
}  // namespace swarm::orchestrator
