// Closed loop without the world server: "flocking" in the fake world of fake_world.hpp. Foot-bots with random
// headings align (heading order parameter), stay together and keep apart.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <optional>

#include "robot_agent/controllers/flocking.hpp"
#include "tests/robot_agent/fake_world.hpp"

namespace swarm::agent {
namespace {

using namespace fake;

ControllerFactory flocking_factory(const FlockingParams& params) {
  return [params](const ControllerContext& context) { return std::make_unique<FlockingController>(params, context); };
}

struct FlockingRun {
  std::optional<double> aligned_at;  // first time from which the order parameter stayed above 0.9
  double final_order = 0;
  double final_heading = 0;      // rad, of the mean heading
  double min_distance = 1e9;     // m, after alignment
  bool stayed_connected = true;  // the flock's range-and-bearing graph never split after alignment
  double travel = 0;             // m, of the centroid
};

FlockingRun run_flocking(const FlockingParams& params, const std::vector<Pose2>& starts, double duration,
                         const WorldOptions& options = {}) {
  FakeFootBotWorld world(starts, flocking_factory(params), options);
  FlockingRun run;
  const auto centroid = [&] {
    double x = 0, y = 0;
    for (const Pose2& p : world.poses()) {
      x += p.x / world.poses().size();
      y += p.y / world.poses().size();
    }
    return std::make_pair(x, y);
  };
  const auto start = centroid();
  const int ticks = static_cast<int>(std::lround(duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    const double order = heading_order(world.poses());
    if (order <= 0.9) {
      run.aligned_at.reset();
    } else if (!run.aligned_at) {
      run.aligned_at = world.time();
    }
    if (run.aligned_at) {
      run.min_distance = std::min(run.min_distance, min_pairwise_distance(world.poses()));
      run.stayed_connected = run.stayed_connected && connected(world.poses(), params.flock_range);
    }
    run.final_order = order;
  }
  double x = 0, y = 0;
  for (const Pose2& p : world.poses()) {
    x += std::cos(p.yaw);
    y += std::sin(p.yaw);
  }
  run.final_heading = std::atan2(y, x);
  const auto end = centroid();
  run.travel = std::hypot(end.first - start.first, end.second - start.second);
  return run;
}

// The asserted runs: 12 foot-bots with random headings at random in a 3 m x 3 m square, occlusion on. Measured
// (seeds 1-8): heading order above 0.9 from 0.9-2.4 s on (final 0.996-0.9999), no two closer than 0.41 m
// afterwards, the flock's graph (2 m) never split, the centroid cruising 5.7-5.9 m in 60 s.
constexpr std::uint64_t kFlockingSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8};

TEST(FlockingClosedLoop, TwelveFootBotsAlignAndStayTogether) {
  WorldOptions options;
  options.occlusions = true;
  const FlockingParams params = default_flocking_params();
  for (const std::uint64_t seed : kFlockingSeeds) {
    const FlockingRun run = run_flocking(params, random_starts(seed, 12, 1.5, 0.4), 60, options);
    std::cout << "seed " << seed << ": aligned at "
              << (run.aligned_at ? std::to_string(*run.aligned_at) + " s" : std::string("never")) << ", order "
              << run.final_order << ", min distance " << run.min_distance << " m, travel " << run.travel << " m\n";
    ASSERT_TRUE(run.aligned_at.has_value()) << "seed " << seed;
    EXPECT_LE(*run.aligned_at, 10.0) << "seed " << seed;
    EXPECT_GT(run.final_order, 0.95);
    EXPECT_GT(run.min_distance, 0.3) << "separation, seed " << seed;
    EXPECT_TRUE(run.stayed_connected) << "cohesion, seed " << seed;
    EXPECT_GT(run.travel, 5.0) << "cruising at 0.1 m/s, seed " << seed;
  }
}

// With a goal direction the flock agrees on it.
TEST(FlockingClosedLoop, GoalDirectionIsFollowed) {
  FlockingParams params = default_flocking_params();
  params.goal_x = 0;
  params.goal_y = 1;
  const FlockingRun run = run_flocking(params, random_starts(1, 12, 1.5, 0.4), 40);
  EXPECT_GT(run.final_order, 0.95);
  EXPECT_NEAR(run.final_heading, kPi / 2, 0.1);
}

// Not run by default: times over 20 seeds (SWARM_ROBOTS, SWARM_GOAL, SWARM_OCCLUSION).
TEST(FlockingClosedLoopSweep, DISABLED_Times) {
  const int robots = std::getenv("SWARM_ROBOTS") ? std::stoi(std::getenv("SWARM_ROBOTS")) : 12;
  FlockingParams params = default_flocking_params();
  if (const char* t = std::getenv("SWARM_GOAL")) params.goal_x = std::stod(t);
  WorldOptions options;
  options.occlusions = std::getenv("SWARM_OCCLUSION") != nullptr;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto starts = random_starts(seed, robots, 1.5, 0.4);
    const FlockingRun run = run_flocking(params, starts, 60, options);
    std::cout << "seed " << seed << ": aligned "
              << (run.aligned_at ? std::to_string(*run.aligned_at) : std::string("never")) << " order "
              << run.final_order << " heading " << run.final_heading << " min distance " << run.min_distance
              << (run.stayed_connected ? "" : " SPLIT") << " travel " << run.travel << "\n";
  }
}

}  // namespace
}  // namespace swarm::agent
