// One robot's link in one direction, on the clock of each time mode (world/server/network_link.hpp).
#include "world/server/network_link.hpp"

#include <gtest/gtest.h>

namespace swarm::world {
namespace {

using scenario::LinkImpairmentDef;
using scenario::TimeMode;

LinkImpairmentDef link(double latency, double loss) {
  LinkImpairmentDef def;
  def.latency = latency;
  def.loss = loss;
  return def;
}

TEST(NetworkLink, AnUnimpairedLinkOnlyCounts) {
  NetworkLink<int> line(LinkImpairmentDef{}, 1, TimeMode::Lockstep, 0.1);
  EXPECT_FALSE(line.impaired());
  for (int i = 0; i < 7; ++i) line.pass();
  const LinkReport r = line.report();
  EXPECT_EQ(r.stats.sent, 7u);
  EXPECT_EQ(r.stats.delivered, 7u);
  EXPECT_EQ(r.stats.dropped, 0u);
  EXPECT_EQ(r.mean_added_delay(), 0.0);
}

TEST(NetworkLink, LockstepCountsDelaysInTicksAndReportsSeconds) {
  // 0.25 s at 10 ticks/s: 2.5 ticks. Offered at tick 4, due at 6.5.
  NetworkLink<int> line(link(0.25, 0), 1, TimeMode::Lockstep, 0.1);
  ASSERT_TRUE(line.offer(4.0, 42, 10));
  std::vector<int> out;
  std::vector<double> due;
  line.take_due(6.4, out, &due);
  EXPECT_TRUE(out.empty());
  EXPECT_DOUBLE_EQ(line.next_due(), 6.5);
  line.take_due(7.0, out, &due);
  ASSERT_EQ(out, std::vector<int>{42});
  EXPECT_DOUBLE_EQ(due[0], 6.5);
  const LinkReport r = line.report();
  EXPECT_EQ(r.stats.delayed, 1u);
  EXPECT_NEAR(r.mean_added_delay(), 0.25, 1e-12);  // the modelled delay, not when it was taken out
}

TEST(NetworkLink, RealtimeKeepsSecondsAndTheBandwidthCap) {
  LinkImpairmentDef def;
  def.bandwidth = 1000;  // bytes/s
  NetworkLink<int> realtime(def, 1, TimeMode::Realtime, 0.1);
  EXPECT_DOUBLE_EQ(decltype(realtime)::clock_params(def, TimeMode::Realtime, 0.1).bandwidth, 1000);
  EXPECT_DOUBLE_EQ(decltype(realtime)::clock_params(def, TimeMode::Lockstep, 0.1).bandwidth, 100);  // per tick
  realtime.offer(0.0, 1, 500);
  realtime.offer(0.0, 2, 500);
  std::vector<int> out;
  realtime.take_due(0.99, out);
  EXPECT_EQ(out, std::vector<int>{1});  // the second waits behind the first: 0.5 s + 0.5 s
  realtime.take_due(1.0, out);
  EXPECT_EQ(out, (std::vector<int>{1, 2}));
}

TEST(NetworkLink, SameSeedSameLossesAndSeedsDifferPerRobotAndDirection) {
  const std::uint64_t a = link_seed(124, "fb0", LinkDirection::Commands);
  EXPECT_EQ(a, link_seed(124, "fb0", LinkDirection::Commands));
  EXPECT_NE(a, link_seed(124, "fb0", LinkDirection::Sensors));
  EXPECT_NE(a, link_seed(124, "fb1", LinkDirection::Commands));
  EXPECT_NE(a, link_seed(125, "fb0", LinkDirection::Commands));
  NetworkLink<int> first(link(0, 0.2), a, TimeMode::Lockstep, 0.1);
  NetworkLink<int> second(link(0, 0.2), a, TimeMode::Lockstep, 0.1);
  std::vector<bool> kept_first, kept_second;
  for (int k = 0; k < 2000; ++k) {
    kept_first.push_back(first.offer(k, k, 10));
    kept_second.push_back(second.offer(k, k, 10));
  }
  EXPECT_EQ(kept_first, kept_second);
  const double loss = static_cast<double>(first.report().stats.dropped) / 2000.0;
  EXPECT_NEAR(loss, 0.2, 0.03);  // 3.4 binomial standard deviations
}

}  // namespace
}  // namespace swarm::world
