#include "world/server/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace swarm::world {
namespace {

TEST(LatencyHistogram, EmptyReportsZero) {
  const LatencyHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.quantile(0.5), 0.0);
  EXPECT_EQ(h.quantile(0.99), 0.0);
  EXPECT_EQ(h.max(), 0.0);
  EXPECT_EQ(h.mean(), 0.0);
}

TEST(LatencyHistogram, CountMeanAndMaxAreExact) {
  LatencyHistogram h;
  for (double s : {0.001, 0.002, 0.003, 0.010}) h.record(s);
  EXPECT_EQ(h.count(), 4u);
  EXPECT_DOUBLE_EQ(h.mean(), 0.004);
  EXPECT_DOUBLE_EQ(h.max(), 0.010);
}

// 1..1000 ms, one sample each: the median is 500 ms and p99 990 ms; the histogram answers the upper edge of the
// bucket holding that rank, so at most one bucket width (a factor 10^(1/20), +12.2 %) above, never below.
TEST(LatencyHistogram, QuantilesAreUpperBoundsWithinOneBucket) {
  LatencyHistogram h;
  for (int ms = 1; ms <= 1000; ++ms) h.record(ms * 1e-3);
  const double width = std::pow(10.0, 1.0 / LatencyHistogram::kBucketsPerDecade);
  EXPECT_GE(h.quantile(0.5), 0.500);
  EXPECT_LE(h.quantile(0.5), 0.500 * width);
  EXPECT_GE(h.quantile(0.99), 0.990);
  EXPECT_LE(h.quantile(0.99), 0.990 * width);
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 1.0);  // capped by the exact maximum
}

TEST(LatencyHistogram, OneSlowSampleIsTheMaximumNotTheMedian) {
  LatencyHistogram h;
  for (int i = 0; i < 999; ++i) h.record(0.0002);
  h.record(2.5);
  EXPECT_LE(h.quantile(0.5), 0.0002 * 1.13);
  EXPECT_LE(h.quantile(0.99), 0.0002 * 1.13);
  EXPECT_DOUBLE_EQ(h.max(), 2.5);
}

TEST(LatencyHistogram, OutOfRangeSamplesLandInTheEndBuckets) {
  LatencyHistogram h;
  h.record(-1.0);
  h.record(std::numeric_limits<double>::quiet_NaN());
  h.record(1e-9);
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.max(), 1e-9);
  EXPECT_LE(h.quantile(1.0), 1e-9);
  h.record(1e4);  // beyond 100 s
  EXPECT_EQ(LatencyHistogram::bucket_of(1e4), LatencyHistogram::kBuckets - 1);
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 1e4);
}

}  // namespace
}  // namespace swarm::world
