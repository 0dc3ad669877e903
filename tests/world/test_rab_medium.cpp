// Tests world/media/rab_medium.cpp: ranges and bearings, emitter range, occlusion, noise, drops, the
// nearest-first bound, determinism, and the grid against the brute force.
#include "world/media/rab_medium.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace swarm::world {
namespace {

RabDevice device(double x, double y, double z, double yaw, double range, std::int32_t owner) {
  RabDevice d;
  d.position = {x, y, z};
  d.yaw = yaw;
  d.range = range;
  d.owner = owner;
  d.payload.fill(static_cast<std::uint8_t>(owner + 1));
  return d;
}

CircleShape foot_bot_body(const RabDevice& d) {
  CircleShape c;
  c.center = d.position.head<2>();
  c.radius = 0.085;
  c.z_min = 0;
  c.z_max = 0.2;
  c.owner = d.owner;
  return c;
}

const RabPacketOut* from(const std::vector<RabPacketOut>& inbox, std::int32_t sender) {
  for (const RabPacketOut& p : inbox) {
    if (p.sender == sender) return &p;
  }
  return nullptr;
}

// A (0,0) heading +x, B (1,0) heading +y, C (0,2) heading +x, all foot-bots at 0.1 m with a 3 m range;
// D an eye-bot 3 m above (0.4, 0) with a 5 m range; E far away at (10, 0).
std::vector<RabDevice> known_layout() {
  return {device(0, 0, 0.1, 0, 3.0, 0), device(1, 0, 0.1, M_PI / 2, 3.0, 1), device(0, 2, 0.1, 0, 3.0, 2),
          device(0.4, 0, 3.1, 0, 5.0, 3), device(10, 0, 0.1, 0, 3.0, 4)};
}

TEST(RabMedium, RangesAndBearingsOfAKnownLayout) {
  const std::vector<RabDevice> devices = known_layout();
  ObstacleSet bodies;
  for (int i = 0; i < 3; ++i) bodies.add_circle(foot_bot_body(devices[static_cast<std::size_t>(i)]));
  bodies.add_circle(foot_bot_body(devices[4]));
  bodies.build_index();
  RabMedium medium(RabMediumParams{}, 1);
  std::vector<std::vector<RabPacketOut>> inbox;
  medium.deliver(devices, bodies, inbox);
  ASSERT_EQ(inbox.size(), 5u);

  // Receiver A, heading +x.
  ASSERT_EQ(inbox[0].size(), 3u);
  EXPECT_EQ(inbox[0][0].sender, 1);  // ordered by sender index
  EXPECT_EQ(inbox[0][1].sender, 2);
  EXPECT_EQ(inbox[0][2].sender, 3);
  EXPECT_NEAR(inbox[0][0].range, 1.0, 1e-12);               // B: offset (1, 0, 0)
  EXPECT_NEAR(inbox[0][0].horizontal_bearing, 0.0, 1e-12);
  EXPECT_NEAR(inbox[0][0].vertical_bearing, 0.0, 1e-12);
  EXPECT_EQ(inbox[0][0].payload, devices[1].payload);
  EXPECT_NEAR(inbox[0][1].range, 2.0, 1e-12);               // C: offset (0, 2, 0), on the left
  EXPECT_NEAR(inbox[0][1].horizontal_bearing, M_PI / 2, 1e-12);
  // D: offset (0.4, 0, 3): range sqrt(0.16 + 9) = 3.026549 (within D's 5 m), vertical atan2(3, 0.4) = 1.438245.
  EXPECT_NEAR(inbox[0][2].range, 3.0265491901, 1e-9);
  EXPECT_NEAR(inbox[0][2].horizontal_bearing, 0.0, 1e-12);
  EXPECT_NEAR(inbox[0][2].vertical_bearing, 1.4382447945, 1e-9);

  // Receiver B, heading +y (yaw pi/2): offsets are rotated by -pi/2, (dx, dy) -> (dy, -dx).
  ASSERT_EQ(inbox[1].size(), 3u);
  // A: offset (-1, 0) -> local (0, 1): bearing +pi/2 (A is on B's left).
  EXPECT_NEAR(from(inbox[1], 0)->range, 1.0, 1e-12);
  EXPECT_NEAR(from(inbox[1], 0)->horizontal_bearing, M_PI / 2, 1e-12);
  // C: offset (-1, 2) -> local (2, 1): bearing atan2(1, 2) = 0.463648, range sqrt 5 = 2.236068.
  EXPECT_NEAR(from(inbox[1], 2)->range, 2.2360679775, 1e-9);
  EXPECT_NEAR(from(inbox[1], 2)->horizontal_bearing, 0.4636476090, 1e-9);
  // D: offset (-0.6, 0, 3) -> local (0, 0.6): bearing pi/2, vertical atan2(3, 0.6) = 1.373401,
  //    range sqrt(0.36 + 9) = 3.059412.
  EXPECT_NEAR(from(inbox[1], 3)->horizontal_bearing, M_PI / 2, 1e-12);
  EXPECT_NEAR(from(inbox[1], 3)->vertical_bearing, 1.3734007669, 1e-9);
  EXPECT_NEAR(from(inbox[1], 3)->range, 3.0594117082, 1e-9);

  // Receiver C: A straight behind-right at (0, -2): -pi/2; B at (1, -2): atan2(-2, 1) = -1.107149;
  // D at (0.4, -2, 3): bearing atan2(-2, 0.4) = -1.373401, vertical atan2(3, sqrt 4.16) = 0.973709.
  ASSERT_EQ(inbox[2].size(), 3u);
  EXPECT_NEAR(from(inbox[2], 0)->horizontal_bearing, -M_PI / 2, 1e-12);
  EXPECT_NEAR(from(inbox[2], 1)->horizontal_bearing, -1.1071487178, 1e-9);
  EXPECT_NEAR(from(inbox[2], 3)->horizontal_bearing, -1.3734007669, 1e-9);
  EXPECT_NEAR(from(inbox[2], 3)->vertical_bearing, 0.9737090693, 1e-9);
  EXPECT_NEAR(from(inbox[2], 3)->range, 3.6276714294, 1e-9);

  // Receiver D hears nobody: A, B and C are 3.03, 3.06 and 3.63 m away, beyond their own 3 m range
  // (the emitter's range decides, even though D's own range is 5 m). E is out of everyone's range.
  EXPECT_TRUE(inbox[3].empty());
  EXPECT_TRUE(inbox[4].empty());
  EXPECT_EQ(from(inbox[0], 4), nullptr);

  const RabStats& stats = medium.stats();
  EXPECT_EQ(stats.in_range, 9u);
  EXPECT_EQ(stats.delivered, 9u);
  EXPECT_EQ(stats.occluded, 0u);
  EXPECT_EQ(stats.dropped, 0u);
}

TEST(RabMedium, BearingIsWrappedToMinusPiExclusivePiInclusive) {
  // Emitter straight behind, a hair to the right: atan2(-1e-17, -1) rounds to -pi; the medium reports +pi.
  std::vector<RabDevice> devices{device(0, 0, 0.1, 0, 3.0, 0), device(-1, -1e-17, 0.1, 0, 3.0, 1),
                                 device(2, 0, 0.1, M_PI, 3.0, 2)};
  ObstacleSet none;
  none.build_index();
  RabMedium medium(RabMediumParams{}, 1);
  std::vector<std::vector<RabPacketOut>> inbox;
  medium.deliver(devices, none, inbox);
  EXPECT_DOUBLE_EQ(from(inbox[0], 1)->horizontal_bearing, M_PI);
  // Device 2 heads -x: device 0 at offset (-2, 0) is straight ahead.
  EXPECT_NEAR(from(inbox[2], 0)->horizontal_bearing, 0.0, 1e-12);
  for (const auto& box : inbox) {
    for (const RabPacketOut& p : box) {
      EXPECT_GT(p.horizontal_bearing, -M_PI);
      EXPECT_LE(p.horizontal_bearing, M_PI);
    }
  }
}

TEST(RabMedium, OcclusionByABoxAndByAThirdRobot) {
  std::vector<RabDevice> devices{device(0, 0, 0.1, 0, 3.0, 0), device(1, 0, 0.1, 0, 3.0, 1)};
  ObstacleSet walls;
  for (const RabDevice& d : devices) walls.add_circle(foot_bot_body(d));
  BoxShape wall;
  wall.center = {0.5, 0};
  wall.half_extents = {0.05, 0.5};
  wall.z_min = 0;
  wall.z_max = 0.5;
  walls.add_box(wall);
  walls.build_index();

  RabMedium occluding(RabMediumParams{}, 1);
  std::vector<std::vector<RabPacketOut>> inbox;
  occluding.deliver(devices, walls, inbox);
  EXPECT_TRUE(inbox[0].empty());
  EXPECT_TRUE(inbox[1].empty());
  EXPECT_EQ(occluding.stats().in_range, 2u);
  EXPECT_EQ(occluding.stats().occluded, 2u);

  // A third robot's body between them, at (0.5, 0): it blocks A<->B, while its own links are clear
  // (its body never occludes its own packets, nor do A's or B's).
  devices.push_back(device(0.5, 0, 0.1, 0, 3.0, 2));
  ObstacleSet bodies;
  for (const RabDevice& d : devices) bodies.add_circle(foot_bot_body(d));
  bodies.build_index();
  RabMedium medium(RabMediumParams{}, 1);
  medium.deliver(devices, bodies, inbox);
  ASSERT_EQ(inbox[0].size(), 1u);
  EXPECT_EQ(inbox[0][0].sender, 2);
  ASSERT_EQ(inbox[1].size(), 1u);
  EXPECT_EQ(inbox[1][0].sender, 2);
  EXPECT_EQ(inbox[2].size(), 2u);
  EXPECT_EQ(medium.stats().occluded, 2u);

  // Occlusion off: everything in range is delivered.
  RabMediumParams transparent;
  transparent.check_occlusions = false;
  RabMedium open(transparent, 1);
  open.deliver(devices, bodies, inbox);
  EXPECT_EQ(inbox[0].size(), 2u);
  EXPECT_EQ(inbox[1].size(), 2u);
  open.deliver(std::vector<RabDevice>(devices.begin(), devices.begin() + 2), walls, inbox);
  EXPECT_EQ(inbox[0].size(), 1u);
  EXPECT_EQ(inbox[1].size(), 1u);
  EXPECT_EQ(open.stats().occluded, 0u);
}

TEST(RabMedium, NonEmittingDevicesStillReceive) {
  std::vector<RabDevice> devices{device(0, 0, 0.1, 0, 3.0, 0), device(1, 0, 0.1, 0, 3.0, 1)};
  devices[1].emitting = false;
  ObstacleSet none;
  none.build_index();
  RabMedium medium(RabMediumParams{}, 1);
  std::vector<std::vector<RabPacketOut>> inbox;
  medium.deliver(devices, none, inbox);
  EXPECT_TRUE(inbox[0].empty());
  ASSERT_EQ(inbox[1].size(), 1u);
  EXPECT_EQ(inbox[1][0].sender, 0);
}

TEST(RabMedium, DropProbabilityIsMeasuredAtItsValue) {
  RabMediumParams params;
  params.packet_drop_prob = 0.3;
  RabMedium medium(params, 777);
  std::vector<RabDevice> devices{device(0, 0, 0.1, 0, 3.0, 0), device(1, 0, 0.1, 0, 3.0, 1)};
  ObstacleSet none;
  none.build_index();
  std::vector<std::vector<RabPacketOut>> inbox;
  for (int tick = 0; tick < 10000; ++tick) medium.deliver(devices, none, inbox);  // 2 packets a tick
  const RabStats& stats = medium.stats();
  ASSERT_EQ(stats.in_range, 20000u);
  EXPECT_EQ(stats.dropped + stats.delivered, 20000u);
  // Binomial standard deviation sqrt(0.3 * 0.7 / 20000) = 0.0032: +-0.015 is 4.6 of them.
  EXPECT_NEAR(static_cast<double>(stats.dropped) / 20000.0, 0.3, 0.015);
}

TEST(RabMedium, NoiseHasTheConfiguredStandardDeviations) {
  RabMediumParams params;
  params.noise_std_dev = 0.05;
  RabMedium medium(params, 4242);
  // Receiver at the origin, emitter 2 m away at bearing 0.5 rad, level: range noise 0.05 m,
  // bearing noise 0.05 / 2 = 0.025 rad.
  std::vector<RabDevice> devices{device(0, 0, 0.1, 0, 3.0, 0),
                                 device(2 * std::cos(0.5), 2 * std::sin(0.5), 0.1, 0, 3.0, 1)};
  devices[0].emitting = false;
  ObstacleSet none;
  none.build_index();
  std::vector<std::vector<RabPacketOut>> inbox;
  const int n = 20000;
  double range_sum = 0, range_sq = 0, bearing_sum = 0, bearing_sq = 0, vertical_sum = 0, vertical_sq = 0;
  for (int tick = 0; tick < n; ++tick) {
    medium.deliver(devices, none, inbox);
    ASSERT_EQ(inbox[0].size(), 1u);
    const RabPacketOut& p = inbox[0][0];
    range_sum += p.range - 2.0;
    range_sq += (p.range - 2.0) * (p.range - 2.0);
    bearing_sum += p.horizontal_bearing - 0.5;
    bearing_sq += (p.horizontal_bearing - 0.5) * (p.horizontal_bearing - 0.5);
    vertical_sum += p.vertical_bearing;
    vertical_sq += p.vertical_bearing * p.vertical_bearing;
  }
  auto std_dev = [n](double sum, double sq) { return std::sqrt(sq / n - (sum / n) * (sum / n)); };
  EXPECT_NEAR(std_dev(range_sum, range_sq), 0.05, 0.05 * 0.05);  // within 5 %
  EXPECT_NEAR(std_dev(bearing_sum, bearing_sq), 0.025, 0.025 * 0.05);
  EXPECT_NEAR(std_dev(vertical_sum, vertical_sq), 0.025, 0.025 * 0.05);
  EXPECT_NEAR(range_sum / n, 0.0, 4 * 0.05 / std::sqrt(n));  // unbiased
  EXPECT_NEAR(bearing_sum / n, 0.0, 4 * 0.025 / std::sqrt(n));
}

TEST(RabMedium, NoisyRangeIsNeverNegative) {
  RabMediumParams params;
  params.noise_std_dev = 0.5;
  RabMedium medium(params, 9);
  std::vector<RabDevice> devices{device(0, 0, 0.1, 0, 3.0, 0), device(0.05, 0, 0.1, 0, 3.0, 1)};
  ObstacleSet none;
  none.build_index();
  std::vector<std::vector<RabPacketOut>> inbox;
  for (int tick = 0; tick < 2000; ++tick) {
    medium.deliver(devices, none, inbox);
    for (const auto& box : inbox) {
      for (const RabPacketOut& p : box) {
        EXPECT_GE(p.range, 0.0);
        EXPECT_GE(p.vertical_bearing, -M_PI / 2);
        EXPECT_LE(p.vertical_bearing, M_PI / 2);
      }
    }
  }
}

TEST(RabMedium, OverTheBoundTheNearestPacketsAreKept) {
  RabMediumParams params;
  params.max_packets_per_receiver = 2;
  RabMedium medium(params, 1);
  // Emitters 1..5 at 0.5, 2.0, 1.0, 2.5, 1.5 m: the nearest two are 1 (0.5 m) and 3 (1.0 m).
  std::vector<RabDevice> devices{device(0, 0, 0.1, 0, 3.0, 0), device(0.5, 0, 0.1, 0, 3.0, 1),
                                 device(0, 2.0, 0.1, 0, 3.0, 2), device(-1.0, 0, 0.1, 0, 3.0, 3),
                                 device(0, -2.5, 0.1, 0, 3.0, 4), device(1.5, 0, 0.1, 0, 3.0, 5)};
  devices[0].emitting = false;
  ObstacleSet none;
  none.build_index();
  std::vector<std::vector<RabPacketOut>> inbox;
  medium.deliver(devices, none, inbox);
  ASSERT_EQ(inbox[0].size(), 2u);
  EXPECT_EQ(inbox[0][0].sender, 1);  // sender order restored after the nearest-first cut
  EXPECT_EQ(inbox[0][1].sender, 3);
  EXPECT_GT(medium.stats().truncated, 0u);
  EXPECT_EQ(medium.stats().in_range, medium.stats().delivered + medium.stats().truncated);
}

std::vector<RabDevice> random_devices(std::size_t count, double half_size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coordinate(-half_size, half_size), height(0.0, 3.0),
      range(1.0, 4.0), yaw(-M_PI, M_PI), unit(0.0, 1.0);
  std::vector<RabDevice> devices;
  for (std::size_t i = 0; i < count; ++i) {
    RabDevice d = device(coordinate(rng), coordinate(rng), unit(rng) < 0.7 ? 0.1 : height(rng), yaw(rng),
                         range(rng), static_cast<std::int32_t>(i));
    d.emitting = unit(rng) < 0.9;
    devices.push_back(d);
  }
  return devices;
}

ObstacleSet obstacles_for(const std::vector<RabDevice>& devices) {
  ObstacleSet set(0.5);
  for (const RabDevice& d : devices) {
    CircleShape c = foot_bot_body(d);
    c.z_min = d.position.z() - 0.1;
    c.z_max = d.position.z() + 0.1;
    set.add_circle(c);
  }
  BoxShape wall;
  wall.center = {1.0, -2.0};
  wall.half_extents = {3.0, 0.1};
  wall.yaw = 0.4;
  wall.z_min = 0;
  wall.z_max = 1.0;
  set.add_box(wall);
  set.build_index();
  return set;
}

void expect_same_inboxes(const std::vector<std::vector<RabPacketOut>>& a,
                         const std::vector<std::vector<RabPacketOut>>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size()) << "receiver " << i;
    for (std::size_t k = 0; k < a[i].size(); ++k) {
      EXPECT_EQ(a[i][k].sender, b[i][k].sender);
      EXPECT_EQ(a[i][k].range, b[i][k].range);  // bit for bit
      EXPECT_EQ(a[i][k].horizontal_bearing, b[i][k].horizontal_bearing);
      EXPECT_EQ(a[i][k].vertical_bearing, b[i][k].vertical_bearing);
      EXPECT_EQ(a[i][k].payload, b[i][k].payload);
    }
  }
}

TEST(RabMedium, SameSeedGivesIdenticalInboxes) {
  const std::vector<RabDevice> devices = random_devices(100, 4.0, 5);
  const ObstacleSet obstacles = obstacles_for(devices);
  RabMediumParams params;
  params.noise_std_dev = 0.02;
  params.packet_drop_prob = 0.1;
  RabMedium first(params, 31), second(params, 31), other(params, 32);
  std::vector<std::vector<RabPacketOut>> a, b, c;
  for (int tick = 0; tick < 3; ++tick) {
    first.deliver(devices, obstacles, a);
    second.deliver(devices, obstacles, b);
    other.deliver(devices, obstacles, c);
    expect_same_inboxes(a, b);
  }
  // A different seed draws different noise.
  bool differs = false;
  for (std::size_t i = 0; i < a.size() && !differs; ++i) {
    differs = a[i].size() != c[i].size() || (!a[i].empty() && a[i][0].range != c[i][0].range);
  }
  EXPECT_TRUE(differs);
}

TEST(RabMedium, GridEqualsBruteForceOnRandomDevices) {
  const std::vector<RabDevice> devices = random_devices(300, 10.0, 11);
  const ObstacleSet obstacles = obstacles_for(devices);
  RabMediumParams params;
  params.noise_std_dev = 0.02;
  params.packet_drop_prob = 0.1;
  params.max_packets_per_receiver = 8;
  RabMediumParams brute_params = params;
  brute_params.use_grid = false;
  RabMedium grid(params, 99), brute(brute_params, 99);
  std::vector<std::vector<RabPacketOut>> a, b;
  for (int tick = 0; tick < 3; ++tick) {
    grid.deliver(devices, obstacles, a);
    brute.deliver(devices, obstacles, b);
    expect_same_inboxes(a, b);
  }
  EXPECT_EQ(grid.stats().in_range, brute.stats().in_range);
  EXPECT_EQ(grid.stats().occluded, brute.stats().occluded);
  EXPECT_EQ(grid.stats().dropped, brute.stats().dropped);
  EXPECT_EQ(grid.stats().delivered, brute.stats().delivered);
  EXPECT_EQ(grid.stats().truncated, brute.stats().truncated);
  // Every path was exercised.
  EXPECT_GT(grid.stats().delivered, 1000u);
  EXPECT_GT(grid.stats().occluded, 10u);
  EXPECT_GT(grid.stats().dropped, 100u);
  EXPECT_GT(grid.stats().truncated, 10u);
  // An explicit cell size larger than the ranges gives the same answer too.
  RabMediumParams coarse = params;
  coarse.grid_cell_size = 7.0;
  RabMedium coarse_grid(coarse, 99), brute_again(brute_params, 99);
  coarse_grid.deliver(devices, obstacles, a);
  brute_again.deliver(devices, obstacles, b);
  expect_same_inboxes(a, b);
}

}  // namespace
}  // namespace swarm::world
