// GroundPhysics (world/physics/ground_physics.cpp): foot-bots as Box2D bodies driven through their wheels. Here:
// robots without contacts are integrated outside Box2D's solver, and must end exactly where Box2D puts them, and
// the hand-over to Box2D when a contact appears must still stop robots at each other and at walls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "world/physics/ground_physics.hpp"

namespace swarm::world {
namespace {

constexpr double kTick = 0.1;
constexpr int kSubsteps = 10;

GroundPhysicsParams params(bool integrate_free_bodies) {
  GroundPhysicsParams p;
  p.integrate_free_bodies = integrate_free_bodies;
  return p;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Pose {
  double x, y, yaw;
};

// A small swarm on varied wheel commands, changed every 20 ticks, some robots near a wall: free bodies, bodies
// near others and the hand-over between them all happen.
std::vector<std::vector<Pose>> drive_swarm(bool integrate_free_bodies, int ticks, int* robot_contacts) {
  const std::vector<scenario::BoxDef> walls = {{"wall", {0, 2.0, 0}, {6, 0.1, 0.5}, 0.0}};
  GroundPhysics physics(params(integrate_free_bodies), FootBotDriveParams{}, walls);
  const int robots = 24;
  for (int i = 0; i < robots; ++i) {
    physics.add_foot_bot(-2.5 + 0.45 * (i % 12), 1.6 - 0.5 * (i / 12), 0.3 * i);
  }
  std::vector<std::vector<Pose>> poses;
  for (int t = 0; t < ticks; ++t) {
    if (t % 20 == 0) {
      for (int i = 0; i < robots; ++i) {
        const double turn = ((i + t / 20) % 3) - 1.0;  // -1, 0, 1: left, straight, right
        physics.set_wheel_command(i, WheelSpeeds{6.0 - 3.0 * turn, 6.0 + 3.0 * turn});
      }
    }
    physics.step(kTick, kSubsteps);
    *robot_contacts += physics.new_robot_contacts();
    std::vector<Pose> now;
    for (int i = 0; i < robots; ++i) {
      const FootBotBodyState& s = physics.foot_bot(i);
      now.push_back({s.x, s.y, s.yaw});
    }
    poses.push_back(now);
  }
  return poses;
}

TEST(GroundPhysics, AFreeRobotEndsBitForBitWhereBox2DsSolverPutsIt) {
  // One robot alone, turning: never a contact, so every sub-step is integrated outside the solver.
  std::vector<FootBotBodyState> ends;
  for (bool free : {false, true}) {
    GroundPhysics physics(params(free), FootBotDriveParams{}, {});
    physics.add_foot_bot(0.3, -0.2, 0.7);
    physics.set_wheel_command(0, WheelSpeeds{4.0, 7.5});
    for (int t = 0; t < 50; ++t) physics.step(kTick, kSubsteps);
    physics.set_wheel_command(0, WheelSpeeds{8.0, 8.0});
    for (int t = 0; t < 50; ++t) physics.step(kTick, kSubsteps);
    ends.push_back(physics.foot_bot(0));
  }
  EXPECT_TRUE(same_bits(ends[0].x, ends[1].x)) << ends[0].x << " vs " << ends[1].x;
  EXPECT_TRUE(same_bits(ends[0].y, ends[1].y)) << ends[0].y << " vs " << ends[1].y;
  EXPECT_TRUE(same_bits(ends[0].yaw, ends[1].yaw)) << ends[0].yaw << " vs " << ends[1].yaw;
  // And it did move: 10 s of driving.
  EXPECT_GT(std::hypot(ends[1].x - 0.3, ends[1].y + 0.2), 0.5);
}

TEST(GroundPhysics, ASwarmWithContactsAndAWallMatchesBox2DAlone) {
  // Robots meet each other and the wall; contacts come and go. The free path only ever takes robots without
  // any contact, whose integration is Box2D's own, so the whole swarm's trajectories agree with Box2D's.
  int reference_contacts = 0, fast_contacts = 0;
  const auto reference = drive_swarm(false, 300, &reference_contacts);
  const auto fast = drive_swarm(true, 300, &fast_contacts);
  EXPECT_GT(reference_contacts, 5);  // the case is worth testing: robots do meet
  EXPECT_EQ(fast_contacts, reference_contacts);
  ASSERT_EQ(reference.size(), fast.size());
  double worst = 0;
  for (std::size_t t = 0; t < reference.size(); ++t) {
    for (std::size_t i = 0; i < reference[t].size(); ++i) {
      worst = std::max(worst, std::hypot(reference[t][i].x - fast[t][i].x, reference[t][i].y - fast[t][i].y));
    }
  }
  EXPECT_EQ(worst, 0.0);
  // Some robot reached the wall (y = 1.95 its face): the static body's contacts are exercised too.
  double highest = -10;
  for (const auto& tick : reference) {
    for (const Pose& p : tick) highest = std::max(highest, p.y);
  }
  EXPECT_GT(highest, 1.95 - 0.085 - 0.01);
}

TEST(GroundPhysics, FreeRobotsDrivenAtEachOtherCollideInsteadOfPassingThrough) {
  // Two robots 1 m apart head-on: both free until Box2D's margins meet, then in contact; they must stop at
  // about a body's width (2 x 0.085 m) instead of passing through each other.
  GroundPhysics physics(params(true), FootBotDriveParams{}, {});
  physics.add_foot_bot(-0.5, 0, 0);
  physics.add_foot_bot(0.5, 0, M_PI);
  physics.set_wheel_command(0, WheelSpeeds{8, 8});
  physics.set_wheel_command(1, WheelSpeeds{8, 8});
  double closest = 1.0;
  int contacts = 0;
  for (int t = 0; t < 60; ++t) {
    physics.step(kTick, kSubsteps);
    contacts += physics.new_robot_contacts();
    const FootBotBodyState& a = physics.foot_bot(0);
    const FootBotBodyState& b = physics.foot_bot(1);
    closest = std::min(closest, std::hypot(a.x - b.x, a.y - b.y));
    EXPECT_LT(a.x, b.x) << "passed through each other at tick " << t;
  }
  EXPECT_GT(closest, 2 * 0.085 - 0.01);
  EXPECT_LT(closest, 2 * 0.085 + 0.01);
  EXPECT_EQ(contacts, 1);  // one robot-robot contact began, and it held
}

TEST(GroundPhysics, AFreeRobotDrivenAtAWallStopsAtIt) {
  const std::vector<scenario::BoxDef> walls = {{"wall", {1.0, 0, 0}, {0.1, 4, 0.5}, 0.0}};
  GroundPhysics physics(params(true), FootBotDriveParams{}, walls);
  physics.add_foot_bot(0, 0, 0);
  physics.set_wheel_command(0, WheelSpeeds{10, 10});
  for (int t = 0; t < 80; ++t) physics.step(kTick, kSubsteps);
  // The wall's face is at x = 0.95; the robot's centre stops a radius before it.
  EXPECT_NEAR(physics.foot_bot(0).x, 0.95 - 0.085, 0.01);
}

}  // namespace
}  // namespace swarm::world
