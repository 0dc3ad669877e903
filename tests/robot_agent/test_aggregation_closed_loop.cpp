// Closed loop without the world server: "aggregation" in the fake world of fake_world.hpp. Foot-bots spread over
// a square gather into one cluster and stop.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <optional>

#include "robot_agent/controllers/aggregation.hpp"
#include "tests/robot_agent/fake_world.hpp"

namespace swarm::agent {
namespace {

using namespace fake;

// The largest distance of a robot from the robots' centroid, m.
double cluster_radius(const std::vector<Pose2>& poses) {
  double cx = 0, cy = 0;
  for (const Pose2& p : poses) {
    cx += p.x / poses.size();
    cy += p.y / poses.size();
  }
  double radius = 0;
  for (const Pose2& p : poses) radius = std::max(radius, std::hypot(p.x - cx, p.y - cy));
  return radius;
}

ControllerFactory aggregation_factory(const AggregationParams& params) {
  return
      [params](const ControllerContext& context) { return std::make_unique<AggregationController>(params, context); };
}

struct AggregationRun {
  std::optional<double> gathered_at;  // first time from which the cluster radius stayed below the bound
  double final_radius = 0;
  double final_speed = 0;  // mean commanded speed at the end, m/s
  double closest = 0;
};

AggregationRun run_aggregation(const AggregationParams& params, const std::vector<Pose2>& starts, double duration,
                               double bound, const WorldOptions& options = {}) {
  FakeFootBotWorld world(starts, aggregation_factory(params), options);
  AggregationRun run;
  const int ticks = static_cast<int>(std::lround(duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    const double radius = cluster_radius(world.poses());
    if (radius >= bound) {
      run.gathered_at.reset();
    } else if (!run.gathered_at) {
      run.gathered_at = world.time();
    }
    run.final_radius = radius;
  }
  run.final_speed = world.mean_commanded_speed();
  run.closest = world.closest_approach();
  return run;
}

// The asserted runs: 12 foot-bots at random in a 5 m x 5 m square (range-and-bearing graph connected at 3 m),
// occlusion on. Measured (seeds 1-8): every robot within 0.85 m of the swarm's centroid from 12.0-18.3 s on, all
// stopped, final cluster radius 0.44-0.65 m (a close-packed cluster of 12 with the proximity gap would be ~0.4 m).
constexpr std::uint64_t kAggregationSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8};
constexpr double kClusterBound = 0.85;  // m

TEST(AggregationClosedLoop, TwelveFootBotsGatherAndStop) {
  WorldOptions options;
  options.occlusions = true;
  for (const std::uint64_t seed : kAggregationSeeds) {
    const auto starts = random_starts(seed, 12, 2.5, 0.3);
    ASSERT_TRUE(connected(starts, kRabRange));
    const AggregationRun run = run_aggregation(default_aggregation_params(), starts, 60, kClusterBound, options);
    std::cout << "seed " << seed << ": gathered at "
              << (run.gathered_at ? std::to_string(*run.gathered_at) + " s" : std::string("never")) << ", radius "
              << run.final_radius << " m, mean speed " << run.final_speed << " m/s, closest " << run.closest << " m\n";
    ASSERT_TRUE(run.gathered_at.has_value()) << "seed " << seed;
    EXPECT_LE(*run.gathered_at, 40.0) << "seed " << seed;
    EXPECT_LT(run.final_radius, kClusterBound);
    EXPECT_LT(run.final_speed, 1e-3) << "stopped, seed " << seed;
  }
}

// Not run by default: times over 20 seeds (SWARM_ROBOTS, SWARM_STOP, SWARM_PROGRESS, SWARM_OCCLUSION).
TEST(AggregationClosedLoopSweep, DISABLED_Times) {
  const int robots = std::getenv("SWARM_ROBOTS") ? std::stoi(std::getenv("SWARM_ROBOTS")) : 12;
  AggregationParams params = default_aggregation_params();
  if (const char* t = std::getenv("SWARM_STOP")) params.stop_distance = std::stod(t);
  if (const char* t = std::getenv("SWARM_PROGRESS")) params.min_progress = std::stod(t);
  WorldOptions options;
  options.occlusions = std::getenv("SWARM_OCCLUSION") != nullptr;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto starts = random_starts(seed, robots, 2.5, 0.3);
    const AggregationRun run = run_aggregation(params, starts, 120, kClusterBound, options);
    std::cout << "seed " << seed << (connected(starts, kRabRange) ? "" : " (disconnected)") << ": gathered "
              << (run.gathered_at ? std::to_string(*run.gathered_at) : std::string("never")) << " radius "
              << run.final_radius << " speed " << run.final_speed << " closest " << run.closest << "\n";
  }
}

}  // namespace
}  // namespace swarm::agent
