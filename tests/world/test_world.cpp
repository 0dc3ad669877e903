// Tests world/world.cpp: the step recipe as a whole (Box2D ground physics with the wheel dynamics, the
// airframes, sensing and the range-and-bearing medium), driven in-process: the timing contract, determinism
// (also across thread counts), driving, walls, dead robots, eye-bot take-off and message delivery.
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace swarm::world {
namespace {

constexpr double kWheelRadius = 0.032;    // r of Table 3.1 (default_foot_bot_drive)
constexpr double kFootBotRadius = 0.085;  // GroundPhysicsParams::foot_bot_radius

scenario::RobotDef foot_bot(const std::string& id, double x, double y, double yaw) {
  scenario::RobotDef robot;
  robot.id = id;
  robot.kind = scenario::RobotKind::FootBot;
  robot.position = {x, y, 0};
  robot.yaw = yaw;
  robot.controller = "none";
  return robot;
}

scenario::RobotDef eye_bot(const std::string& id, double x, double y, double z) {
  scenario::RobotDef robot = foot_bot(id, x, y, 0);
  robot.kind = scenario::RobotKind::EyeBot;
  robot.position = {x, y, z};
  robot.rab_range = 5;
  return robot;
}

// A 20 m x 20 m arena without walls, 10 ticks per second, 10 physics iterations, range-and-bearing on.
scenario::Scenario open_arena(std::vector<scenario::RobotDef> robots) {
  scenario::Scenario s;
  s.file = "test_world";
  s.experiment.ticks_per_second = 10;
  s.experiment.random_seed = 7;
  s.arena.size = {20, 20, 5};
  s.arena.center = {0, 0, 2.5};
  s.robots = std::move(robots);
  s.rab.present = true;
  s.physics.iterations = 10;
  return s;
}

scenario::BoxDef wall(const std::string& id, double x, double y, double size_x, double size_y) {
  scenario::BoxDef box;
  box.id = id;
  box.position = {x, y, 0};
  box.size = {size_x, size_y, 0.5};
  return box;
}

FootBotCommandIn wheels(double left, double right) {
  FootBotCommandIn command;
  command.wheels.left = left;
  command.wheels.right = right;
  return command;
}

void step_for(World& world, int ticks) {
  for (int t = 0; t < ticks; ++t) world.step();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(World, ACommandTakesEffectInTheReadingsOfTheNextTick) {
  World world(open_arena({foot_bot("fb0", 0, 0, 0), foot_bot("fb1", 1, 0, M_PI)}));
  step_for(world, 3);
  ASSERT_EQ(world.tick(), 3u);
  const RobotPose at_k = world.pose(0);
  EXPECT_EQ(world.foot_bot_senses(0).pose.x, at_k.x);

  // Commands computed from tick k's readings are set between the steps: the readings of tick k do not change.
  FootBotCommandIn command = wheels(5, 5);
  command.rab_data.fill(0x5a);
  world.set_command(0, command);
  EXPECT_EQ(world.pose(0).x, at_k.x);
  EXPECT_EQ(world.foot_bot_senses(0).pose.x, at_k.x);
  ASSERT_EQ(world.rab_inbox(1).size(), 1u);
  EXPECT_EQ(world.rab_inbox(1)[0].payload[0], 0) << "tick k's inbox holds what was sent before the command";

  // The step to k + 1 applies them: the pose, the readings and the inbox of tick k + 1 show their effect.
  world.step();
  ASSERT_EQ(world.tick(), 4u);
  EXPECT_GT(world.pose(0).x, at_k.x);
  EXPECT_EQ(world.foot_bot_senses(0).pose.x, world.pose(0).x);
  EXPECT_EQ(world.pose(1).x, 1.0f) << "the robot without a command has not moved";
  ASSERT_EQ(world.rab_inbox(1).size(), 1u);
  EXPECT_EQ(world.rab_inbox(1)[0].payload[0], 0x5a);
}

TEST(World, TickZeroReadingsAreThePlacement) {
  World world(open_arena({foot_bot("fb0", 0.5, -0.25, 0.3)}));
  EXPECT_EQ(world.tick(), 0u);
  EXPECT_DOUBLE_EQ(world.time(), 0.0);
  const FootBotSenses& senses = world.foot_bot_senses(0);
  EXPECT_NEAR(senses.pose.x, 0.5, 1e-6);  // Box2D keeps positions as floats
  EXPECT_NEAR(senses.pose.y, -0.25, 1e-6);
  EXPECT_NEAR(senses.pose.yaw, 0.3, 1e-6);
  for (double value : senses.proximity.value) EXPECT_EQ(value, 0.0);
}

// A closed loop through every stage: each robot turns away from what its proximity ring sees, and broadcasts.
void drive_from_readings(World& world) {
  for (std::size_t i = 0; i < world.robot_count(); ++i) {
    const ProximityScan& scan = world.foot_bot_senses(i).proximity;
    double left_side = 0, right_side = 0;
    for (std::size_t s = 0; s < scan.value.size(); ++s) (scan.angle[s] > 0 ? left_side : right_side) += scan.value[s];
    FootBotCommandIn command = wheels(left_side > right_side ? 6 : 4 + 0.1 * static_cast<double>(i % 7),
                                      right_side > left_side ? 6 : 5);
    command.rab_data[0] = static_cast<std::uint8_t>(i);
    command.rab_data[1] = static_cast<std::uint8_t>(world.tick());
    world.set_command(i, command);
  }
}

// 60 foot-bots packed on a 0.5 m lattice inside walls, so that they collide, see each other and occlude.
scenario::Scenario crowded_box() {
  std::vector<scenario::RobotDef> robots;
  for (int i = 0; i < 60; ++i) {
    robots.push_back(foot_bot("fb" + std::to_string(i), -2.25 + 0.5 * (i % 10), -1.25 + 0.5 * (i / 10), 0.37 * i));
  }
  scenario::Scenario s = open_arena(std::move(robots));
  s.arena.boxes = {wall("north", 0, 3.05, 6.2, 0.1), wall("south", 0, -3.05, 6.2, 0.1),
                   wall("east", 3.05, 0, 0.1, 6.2), wall("west", -3.05, 0, 0.1, 6.2)};
  return s;
}

void expect_identical(const World& a, const World& b) {
  ASSERT_EQ(a.robot_count(), b.robot_count());
  for (std::size_t i = 0; i < a.robot_count(); ++i) {
    const RobotPose pa = a.pose(i), pb = b.pose(i);
    EXPECT_TRUE(same_bits(pa.x, pb.x) && same_bits(pa.y, pb.y) && same_bits(pa.yaw, pb.yaw)) << "robot " << i;
    for (std::size_t s = 0; s < 24; ++s) {
      EXPECT_TRUE(same_bits(a.foot_bot_senses(i).proximity.value[s], b.foot_bot_senses(i).proximity.value[s]));
    }
    ASSERT_EQ(a.rab_inbox(i).size(), b.rab_inbox(i).size()) << "robot " << i;
    for (std::size_t k = 0; k < a.rab_inbox(i).size(); ++k) {
      EXPECT_EQ(a.rab_inbox(i)[k].sender, b.rab_inbox(i)[k].sender);
      EXPECT_TRUE(same_bits(a.rab_inbox(i)[k].range, b.rab_inbox(i)[k].range));
      EXPECT_TRUE(same_bits(a.rab_inbox(i)[k].horizontal_bearing, b.rab_inbox(i)[k].horizontal_bearing));
      EXPECT_EQ(a.rab_inbox(i)[k].payload, b.rab_inbox(i)[k].payload);
    }
  }
  EXPECT_EQ(a.rab_stats().in_range, b.rab_stats().in_range);
  EXPECT_EQ(a.rab_stats().occluded, b.rab_stats().occluded);
  EXPECT_EQ(a.rab_stats().delivered, b.rab_stats().delivered);
  EXPECT_EQ(a.robot_collisions(), b.robot_collisions());
}

TEST(World, SameScenarioAndCommandsGiveBitIdenticalRuns) {
  const scenario::Scenario scenario = crowded_box();
  World first(scenario), second(scenario);
  for (int t = 0; t < 100; ++t) {
    drive_from_readings(first);
    drive_from_readings(second);
    first.step();
    second.step();
  }
  expect_identical(first, second);
  // The run did exercise what determinism is about: contacts, proximity readings and occlusions.
  EXPECT_GT(first.robot_collisions(), 0u);
  EXPECT_GT(first.rab_stats().occluded, 0u);
  bool any_reading = false;
  for (std::size_t i = 0; i < first.robot_count(); ++i) {
    for (double value : first.foot_bot_senses(i).proximity.value) any_reading = any_reading || value > 0;
  }
  EXPECT_TRUE(any_reading);
}

TEST(World, ThreadsDoNotChangeTheResults) {
  const scenario::Scenario scenario = crowded_box();
  WorldParams two_threads = default_world_params();
  two_threads.threads = 2;
  WorldParams three_threads = default_world_params();
  three_threads.threads = 3;
  World one(scenario), two(scenario, two_threads), three(scenario, three_threads);
  for (int t = 0; t < 50; ++t) {
    drive_from_readings(one);
    drive_from_readings(two);
    drive_from_readings(three);
    one.step();
    two.step();
    three.step();
  }
  expect_identical(one, two);
  expect_identical(one, three);
}

TEST(World, ThreadCountOutsideItsRangeIsRejected) {
  WorldParams params = default_world_params();
  params.threads = 0;
  EXPECT_THROW(World(open_arena({foot_bot("fb0", 0, 0, 0)}), params), std::invalid_argument);
}

TEST(World, AFootBotCommandedStraightDrivesAlongItsHeadingAtRTimesOmega) {
  const double yaw = 0.7;
  World world(open_arena({foot_bot("fb0", 0, 0, yaw)}));
  world.set_command(0, wheels(5, 5));
  step_for(world, 10);  // 1 s: the wheels reach their steady state within 0.2 s
  const RobotPose start = world.pose(0);
  step_for(world, 20);  // 2 s at steady state
  const RobotPose end = world.pose(0);
  const double dx = end.x - start.x, dy = end.y - start.y;
  // Along the heading, sideways nothing: the wheels do not slip.
  const double along = dx * std::cos(yaw) + dy * std::sin(yaw);
  const double across = -dx * std::sin(yaw) + dy * std::cos(yaw);
  EXPECT_NEAR(across, 0.0, 1e-3);
  EXPECT_NEAR(end.yaw, yaw, 1e-4);
  // v = r w = 0.032 * 5 = 0.16 m/s, less the P loop's steady-state error of 0.044 rad/s (0.9 %).
  EXPECT_NEAR(along / 2.0, kWheelRadius * 5, 0.02 * kWheelRadius * 5);
}

TEST(World, AFootBotDrivingIntoAWallStopsAtTheWall) {
  scenario::Scenario s = open_arena({foot_bot("fb0", 0, 0, 0)});
  s.arena.boxes = {wall("wall", 1.0, 0, 0.1, 2.0)};  // its face at x = 0.95
  World world(s);
  world.set_command(0, wheels(10, 10));  // 0.32 m/s: 1.9 m in 6 s without the wall
  step_for(world, 60);
  const RobotPose p = world.pose(0);
  const double face = 0.95;
  EXPECT_LT(p.x, face - kFootBotRadius + 0.01) << "the body passed into the wall";
  EXPECT_GT(p.x, face - kFootBotRadius - 0.02) << "the robot stopped short of the wall";
  EXPECT_NEAR(p.y, 0.0, 0.01);
  // Pressed against it, the front proximity sensors see the wall.
  EXPECT_GT(world.foot_bot_senses(0).proximity.value[0], 0.5);
  EXPECT_GT(world.foot_bot_senses(0).proximity.value[23], 0.5);
}

TEST(World, ADeadFootBotStops) {
  World world(open_arena({foot_bot("fb0", 0, 0, 0)}));
  world.set_command(0, wheels(8, 8));
  step_for(world, 10);
  ASSERT_GT(world.pose(0).x, 0.1);
  world.set_alive(0, false);
  EXPECT_FALSE(world.alive(0));
  world.set_command(0, wheels(8, 8));  // a dead robot's commands are ignored
  step_for(world, 10);                 // the wheels spin down (well within 1 s)
  const RobotPose stopped = world.pose(0);
  step_for(world, 10);
  EXPECT_NEAR(world.pose(0).x, stopped.x, 1e-6);
  EXPECT_NEAR(world.pose(0).y, stopped.y, 1e-6);
}

TEST(World, AnEyeBotCommandedToGoToThreeMetresReachesIt) {
  World world(open_arena({eye_bot("eb0", 0, 0, 0)}));
  EyeBotCommandIn command;
  command.setpoint.mode = AirframeMode::GoTo;
  command.setpoint.position = {0, 0, 3.0};
  world.set_command(0, command);
  step_for(world, 150);  // 15 s
  EXPECT_NEAR(world.pose(0).z, 3.0, 0.05);
  EXPECT_NEAR(world.eye_bot_senses(0).altitude, 3.0, 0.05);
  EXPECT_EQ(world.eye_bot_senses(0).flight_state, AirframeFlightState::Flying);
  EXPECT_NEAR(world.pose(0).x, 0.0, 0.05);
  EXPECT_NEAR(world.pose(0).y, 0.0, 0.05);
}

TEST(World, RangeAndBearingPacketsArriveAfterOneStepWithThePayload) {
  // fb0 emits; fb1 is 1.5 m away (within 3 m), fb2 is 4 m away (beyond), eb0 hovers over fb1 (5 m range).
  World world(open_arena({foot_bot("fb0", 0, 0, 0), foot_bot("fb1", 1.5, 0, M_PI / 2), foot_bot("fb2", -4, 0, 0),
                          eye_bot("eb0", 1.5, 0, 2.0)}));
  for (std::size_t i = 0; i < world.robot_count(); ++i) EXPECT_TRUE(world.rab_inbox(i).empty());
  FootBotCommandIn command;
  for (std::size_t b = 0; b < command.rab_data.size(); ++b) command.rab_data[b] = static_cast<std::uint8_t>(b + 1);
  world.set_command(0, command);
  world.step();

  const std::vector<RabPacketOut>& inbox = world.rab_inbox(1);
  const RabPacketOut* from_fb0 = nullptr;
  for (const RabPacketOut& packet : inbox) {
    if (packet.sender == 0) from_fb0 = &packet;
  }
  ASSERT_NE(from_fb0, nullptr);
  EXPECT_EQ(from_fb0->payload, command.rab_data);
  EXPECT_NEAR(from_fb0->range, 1.5, 1e-5);
  // fb1 faces +y, so fb0 (at -x from it) is to its left: +pi/2.
  EXPECT_NEAR(from_fb0->horizontal_bearing, M_PI / 2, 1e-5);
  EXPECT_NEAR(from_fb0->vertical_bearing, 0.0, 1e-12);
  for (const RabPacketOut& packet : world.rab_inbox(2)) EXPECT_NE(packet.sender, 0) << "4 m is beyond 3 m";
  bool eye_bot_heard = false;
  for (const RabPacketOut& packet : world.rab_inbox(3)) eye_bot_heard = eye_bot_heard || packet.sender == 0;
  EXPECT_TRUE(eye_bot_heard);
}

// The fast paths the World's sensing and medium take (world/sensors/obstacles.hpp) against the reference
// queries they stand in for, on random layouts: the same answers, query by query.

ObstacleSet random_obstacles(std::mt19937_64& rng, int circles, double half_size = 6) {
  std::uniform_real_distribution<double> coordinate(-half_size, half_size), radius(0.05, 0.3), height(0, 3), unit(0, 1),
      angle(-M_PI, M_PI);
  ObstacleSet set(1.0);
  for (int i = 0; i < circles; ++i) {
    CircleShape c;
    c.center = {coordinate(rng), coordinate(rng)};
    c.radius = radius(rng);
    const bool flying = unit(rng) < 0.2;
    c.z_min = flying ? height(rng) : 0;
    c.z_max = c.z_min + (flying ? 0.2 : 0.146);
    c.owner = unit(rng) < 0.9 ? i : -1;
    set.add_circle(c);
  }
  for (int b = 0; b < 3; ++b) {
    BoxShape box;
    box.center = {coordinate(rng), coordinate(rng)};
    box.half_extents = {0.05 + 2 * unit(rng), 0.05 + 0.3 * unit(rng)};
    box.yaw = angle(rng);
    box.z_max = 0.5;
    set.add_box(box);
  }
  set.build_index();
  return set;
}

// half_size 6: about 3 circles per m^2; half_size 1.5: about 45, so that sectors overflow into everywhere_.
void expect_fan_answers_like_segment_blocked(double half_size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1), angle(-M_PI, M_PI), height(0, 3);
  const ObstacleSet set = random_obstacles(rng, 400, half_size);
  SegmentFan fan;
  int blocked = 0, clear = 0;
  for (int hub_index = 0; hub_index < 300; ++hub_index) {
    const double reach = 0.5 + 3 * unit(rng);
    const Eigen::Vector3d hub(half_size * (2 * unit(rng) - 1), half_size * (2 * unit(rng) - 1),
                              unit(rng) < 0.7 ? 0.1 : height(rng));
    const std::int32_t ignore_hub = static_cast<std::int32_t>(rng() % 400);
    // Every other hub through a region gathered around it first, as the medium does for a cell.
    if (hub_index % 2 == 0) {
      const Eigen::Vector2d around = Eigen::Vector2d::Constant(reach + 1.0 + unit(rng));
      fan.gather_region(set, hub.head<2>() - around, hub.head<2>() + around);
    }
    fan.gather(set, hub, ignore_hub, reach);
    for (int q = 0; q < 60; ++q) {
      // Mostly within reach, some beyond it, some straight above the hub.
      const double length = q % 10 == 9 ? 0.0 : reach * (q % 10 == 8 ? 1.5 : unit(rng));
      const double direction = angle(rng);
      const Eigen::Vector3d a(hub.x() + length * std::cos(direction), hub.y() + length * std::sin(direction),
                              unit(rng) < 0.7 ? 0.1 : height(rng));
      const std::int32_t ignore_a = static_cast<std::int32_t>(rng() % 400);
      const bool expected = set.segment_blocked(a, hub, ignore_a, ignore_hub);
      ASSERT_EQ(fan.blocked(a, ignore_a), expected) << "hub " << hub_index << " query " << q;
      (expected ? blocked : clear) += 1;
    }
  }
  EXPECT_GT(blocked, 1000);  // both answers were exercised
  EXPECT_GT(clear, 1000);
}

TEST(WorldFastPaths, SegmentFanAnswersLikeSegmentBlocked) { expect_fan_answers_like_segment_blocked(6, 2024); }

TEST(WorldFastPaths, SegmentFanAnswersLikeSegmentBlockedInACrowd) {
  expect_fan_answers_like_segment_blocked(1.5, 2025);
}

// half_size 6: a few shapes around a point; half_size 0.6: hundreds, more than NearbyObstacles holds.
void expect_nearby_answers_like_raycast(double half_size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1), angle(-M_PI, M_PI);
  const ObstacleSet set = random_obstacles(rng, 600, half_size);
  int hits = 0;
  for (int p = 0; p < 2000; ++p) {
    const Eigen::Vector2d center(half_size * (2 * unit(rng) - 1), half_size * (2 * unit(rng) - 1));
    const double z = unit(rng) < 0.8 ? 0.05 : 3 * unit(rng);
    const std::int32_t self = static_cast<std::int32_t>(rng() % 600);
    const double reach = 0.185;  // body radius + range, as the proximity ring casts
    const NearbyObstacles nearby = set.nearby(center, reach, z, self);
    for (int r = 0; r < 24; ++r) {
      const Eigen::Vector2d direction(std::cos(angle(rng)), std::sin(angle(rng)));
      const Eigen::Vector2d origin = center + 0.085 * direction.normalized();
      const RayHit expected = set.raycast_2d(origin, direction, 0.1, z, self);
      const RayHit got = nearby.raycast_2d(origin, direction, 0.1);
      ASSERT_EQ(got.hit, expected.hit) << "point " << p << " ray " << r;
      if (expected.hit) {
        ASSERT_EQ(got.distance, expected.distance);
        ++hits;
      }
      if (nearby.empty()) {
        ASSERT_FALSE(expected.hit);
      }
    }
  }
  EXPECT_GT(hits, 500);
}

TEST(WorldFastPaths, NearbyObstaclesAnswerLikeRaycast) { expect_nearby_answers_like_raycast(6, 77); }

TEST(WorldFastPaths, NearbyObstaclesAnswerLikeRaycastInACrowd) { expect_nearby_answers_like_raycast(0.6, 78); }

}  // namespace
}  // namespace swarm::world
