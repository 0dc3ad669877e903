#pragma once
// A bounded-memory latency histogram for the world server's timing figures (command round trip, tick wall
// time): logarithmic buckets, kBucketsPerDecade per factor of ten from kMinSeconds up, so a quantile is known to
// within one bucket (about 12 %) whatever the run's length; count, mean and maximum are exact.
//
// A pure unit: no clock, no DDS. The caller measures and records seconds.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace swarm::world {

class LatencyHistogram {
 public:
  static constexpr double kMinSeconds = 1e-6;  // everything below lands in bucket 0
  static constexpr int kBucketsPerDecade = 20;
  static constexpr int kDecades = 8;            // 1 us .. 100 s; above lands in the last bucket
  static constexpr int kBuckets = kBucketsPerDecade * kDecades;

  void record(double seconds) {
    if (!(seconds >= 0.0)) seconds = 0.0;  // NaN and negative durations (a clock step) count as zero
    ++buckets_[static_cast<std::size_t>(bucket_of(seconds))];
    ++count_;
    sum_ += seconds;
    max_ = std::max(max_, seconds);
  }

  std::uint64_t count() const { return count_; }
  double mean() const { return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_); }
  double max() const { return max_; }

  // The q-quantile (q in [0,1]) as the upper edge of the bucket holding it, capped by the exact maximum: an
  // upper bound within one bucket width. 0 when nothing was recorded.
  double quantile(double q) const {
    if (count_ == 0) return 0.0;
    q = std::clamp(q, 0.0, 1.0);
    // The rank of the quantile, 1-based: the smallest sample count that covers q of the samples.
    const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
      seen += buckets_[static_cast<std::size_t>(b)];
      // The last bucket is open-ended: its samples are only known to be at most the maximum.
      if (seen >= rank) return b == kBuckets - 1 ? max_ : std::min(upper_edge(b), max_);
    }
    return max_;
  }

  static int bucket_of(double seconds) {
    if (seconds <= kMinSeconds) return 0;
    const int b = static_cast<int>(std::floor(std::log10(seconds / kMinSeconds) * kBucketsPerDecade));
    return std::clamp(b, 0, kBuckets - 1);
  }
  static double upper_edge(int bucket) {
    return kMinSeconds * std::pow(10.0, static_cast<double>(bucket + 1) / kBucketsPerDecade);
  }

 private:
  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  double max_ = 0.0;
};

}  // namespace swarm::world
