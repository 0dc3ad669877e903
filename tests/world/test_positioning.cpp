// Tests world/sensors/positioning.cpp and the portable random draws it defines.
#include "world/sensors/positioning.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swarm::world {
namespace {

TEST(Positioning, ExactWithoutNoiseAndDrawsNothing) {
  std::mt19937_64 rng(1);
  std::mt19937_64 untouched(1);
  const PositioningReading r = sense_positioning(PositioningParams{}, {1.5, -2.0, 0.25}, 0.7, rng);
  EXPECT_EQ(r.position, Eigen::Vector3d(1.5, -2.0, 0.25));
  EXPECT_EQ(r.yaw, 0.7);
  EXPECT_EQ(rng(), untouched());  // the stream was not advanced
}

TEST(Positioning, NoiseHasTheConfiguredStandardDeviation) {
  PositioningParams params;
  params.position_noise_std_dev = 0.02;
  params.yaw_noise_std_dev = 0.05;
  std::mt19937_64 rng(2024);
  const Eigen::Vector3d truth(1.0, 2.0, 3.0);
  const int n = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  double yaw_sum = 0, yaw_sum_sq = 0;
  for (int k = 0; k < n; ++k) {
    const PositioningReading r = sense_positioning(params, truth, 0.0, rng);
    const Eigen::Vector3d e = r.position - truth;
    sum += e;
    sum_sq += e.cwiseProduct(e);
    yaw_sum += r.yaw;
    yaw_sum_sq += r.yaw * r.yaw;
  }
  for (int axis = 0; axis < 3; ++axis) {
    const double mean = sum[axis] / n;
    const double std_dev = std::sqrt(sum_sq[axis] / n - mean * mean);
    EXPECT_NEAR(std_dev, 0.02, 0.1 * 0.02) << "axis " << axis;
    EXPECT_NEAR(mean, 0.0, 4 * 0.02 / std::sqrt(n));  // unbiased (4 standard errors)
  }
  const double yaw_mean = yaw_sum / n;
  EXPECT_NEAR(std::sqrt(yaw_sum_sq / n - yaw_mean * yaw_mean), 0.05, 0.1 * 0.05);
}

TEST(Positioning, NoisyYawStaysWrapped) {
  PositioningParams params;
  params.yaw_noise_std_dev = 0.5;
  std::mt19937_64 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const double yaw = sense_positioning(params, Eigen::Vector3d::Zero(), M_PI - 0.01, rng).yaw;
    EXPECT_GT(yaw, -M_PI);
    EXPECT_LE(yaw, M_PI);
  }
}

TEST(Positioning, PortableDrawsArePinned) {
  // mt19937_64's output is fixed by the standard (the 10000th draw from the default seed is
  // 9981545732273789042), so these values are the same with every standard library.
  std::mt19937_64 rng(5489);
  for (int k = 0; k < 9999; ++k) rng();
  EXPECT_EQ(rng(), 9981545732273789042ULL);
  std::mt19937_64 a(5489);
  // First draw 14514284786278117030: (>> 11) * 2^-53 = 7087053118299861 / 2^53 = 0.7868209548678019
  EXPECT_EQ(portable_uniform(a), 7087053118299861.0 / 9007199254740992.0);
  EXPECT_NEAR(7087053118299861.0 / 9007199254740992.0, 0.7868209548678019, 1e-16);
  std::mt19937_64 b(99);
  for (int k = 0; k < 1000; ++k) {
    const double u = portable_uniform(b);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

}  // namespace
}  // namespace swarm::world
