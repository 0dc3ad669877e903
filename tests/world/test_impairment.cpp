// The network impairment delay line: latency, jitter, loss, bandwidth cap, reordering, reproducibility.
#include "world/server/impairment.hpp"

#include <gtest/gtest.h>

namespace swarm::world {
namespace {

TEST(DelayLine, PassesEverythingAtOnceWhenInactive) {
  DelayLine<int> line(ImpairmentParams{}, 1);
  EXPECT_FALSE(line.params().active());
  std::vector<int> out;
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(line.push(1.0, i, 100));
  line.pop_due(1.0, out);
  EXPECT_EQ(out, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(line.stats().delayed, 0u);
  EXPECT_EQ(line.stats().delivered, 5u);
}

TEST(DelayLine, FixedLatencyDelaysByExactlyThatMuch) {
  ImpairmentParams p;
  p.latency = 0.05;
  DelayLine<int> line(p, 1);
  std::vector<int> out;
  line.push(1.0, 7, 10);
  line.pop_due(1.049, out);
  EXPECT_TRUE(out.empty());
  EXPECT_DOUBLE_EQ(line.next_due(), 1.05);
  line.pop_due(1.05, out);
  EXPECT_EQ(out, (std::vector<int>{7}));
  EXPECT_EQ(line.stats().delayed, 1u);
}

TEST(DelayLine, ReportsDueTimesAndTheAddedDelay) {
  ImpairmentParams p;
  p.latency = 0.05;
  DelayLine<int> line(p, 1);
  line.push(1.0, 7, 10);
  line.push(2.0, 8, 10);
  std::vector<int> out;
  std::vector<double> due;
  line.pop_due(3.0, out, &due);  // taken out late: the added delay is still the modelled one
  EXPECT_EQ(out, (std::vector<int>{7, 8}));
  EXPECT_EQ(due, (std::vector<double>{1.05, 2.05}));
  EXPECT_NEAR(line.stats().added_delay, 0.1, 1e-12);
}

TEST(DelayLine, JitterStaysInItsWindowAndKeepsOrder) {
  ImpairmentParams p;
  p.latency = 0.02;
  p.jitter = 0.03;
  DelayLine<int> line(p, 3);
  std::vector<int> out;
  for (int i = 0; i < 1000; ++i) {
    line.push(i * 0.01, i, 10);
  }
  // Without reordering the line is FIFO: deliveries come in offer order, each within [latency, latency+jitter]
  // of its offer or held back behind an earlier one.
  for (int step = 0; step <= 1100; ++step) line.pop_due(step * 0.01, out);
  ASSERT_EQ(out.size(), 1000u);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(out[i], i);
  EXPECT_EQ(line.stats().reordered, 0u);
}

TEST(DelayLine, LossRateMatchesForAFixedSeed) {
  ImpairmentParams p;
  p.loss = 0.2;
  DelayLine<int> line(p, 42);
  int kept = 0;
  for (int i = 0; i < 20000; ++i) kept += line.push(0, i, 1) ? 1 : 0;
  EXPECT_NEAR(1.0 - kept / 20000.0, 0.2, 0.01);
  EXPECT_EQ(line.stats().dropped + static_cast<std::uint64_t>(kept), 20000u);
}

TEST(DelayLine, BandwidthCapSerialisesMessages) {
  ImpairmentParams p;
  p.bandwidth = 1000;  // bytes/s: a 100-byte message occupies the link for 0.1 s
  DelayLine<int> line(p, 1);
  for (int i = 0; i < 3; ++i) line.push(0.0, i, 100);
  std::vector<int> out;
  line.pop_due(0.099, out);
  EXPECT_TRUE(out.empty());
  line.pop_due(0.1, out);
  EXPECT_EQ(out, (std::vector<int>{0}));
  line.pop_due(0.2 + 1e-12, out);
  EXPECT_EQ(out, (std::vector<int>{0, 1}));
  line.pop_due(0.3 + 1e-12, out);  // 0.1 + 0.1 + 0.1 is a hair above 0.3 in doubles
  EXPECT_EQ(out, (std::vector<int>{0, 1, 2}));
}

TEST(DelayLine, ReorderingLetsMessagesOvertake) {
  ImpairmentParams p;
  p.latency = 0.01;
  p.jitter = 0.2;
  p.reorder = 0.5;
  DelayLine<int> line(p, 9);
  for (int i = 0; i < 200; ++i) line.push(i * 0.001, i, 10);
  std::vector<int> out;
  line.pop_due(10.0, out);
  ASSERT_EQ(out.size(), 200u);
  int inversions = 0;
  for (std::size_t i = 1; i < out.size(); ++i) inversions += out[i] < out[i - 1] ? 1 : 0;
  EXPECT_GT(inversions, 10);
  EXPECT_GT(line.stats().reordered, 10u);
}

TEST(DelayLine, SameSeedSameFate) {
  ImpairmentParams p;
  p.loss = 0.3;
  p.jitter = 0.05;
  p.reorder = 0.2;
  DelayLine<int> a(p, 5), b(p, 5);
  std::vector<int> out_a, out_b;
  for (int i = 0; i < 500; ++i) {
    a.push(i * 0.01, i, 10);
    b.push(i * 0.01, i, 10);
    a.pop_due(i * 0.01, out_a);
    b.pop_due(i * 0.01, out_b);
  }
  EXPECT_EQ(out_a, out_b);
  EXPECT_EQ(a.stats().dropped, b.stats().dropped);
}

}  // namespace
}  // namespace swarm::world
