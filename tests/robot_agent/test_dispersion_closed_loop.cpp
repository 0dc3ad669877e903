// Closed loop without the world server: "dispersion" in the fake world of fake_world.hpp. Foot-bots packed in a
// small square spread until no two are closer than `distance`, then stop.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <optional>

#include "robot_agent/controllers/dispersion.hpp"
#include "tests/robot_agent/fake_world.hpp"

namespace swarm::agent {
namespace {

using namespace fake;

ControllerFactory dispersion_factory(const DispersionParams& params) {
  return [params](const ControllerContext& context) { return std::make_unique<DispersionController>(params, context); };
}

struct DispersionRun {
  std::optional<double> dispersed_at;  // first time from which the minimum pairwise distance stayed above it
  double final_min_distance = 0;
  double final_speed = 0;
  double spread = 0;  // m, the largest distance from the centroid at the end
};

DispersionRun run_dispersion(const DispersionParams& params, const std::vector<Pose2>& starts, double duration,
                             const WorldOptions& options = {}) {
  FakeFootBotWorld world(starts, dispersion_factory(params), options);
  DispersionRun run;
  const int ticks = static_cast<int>(std::lround(duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    const double closest = min_pairwise_distance(world.poses());
    if (closest <= params.distance) {
      run.dispersed_at.reset();
    } else if (!run.dispersed_at) {
      run.dispersed_at = world.time();
    }
    run.final_min_distance = closest;
  }
  run.final_speed = world.mean_commanded_speed();
  double cx = 0, cy = 0;
  for (const Pose2& p : world.poses()) {
    cx += p.x / world.poses().size();
    cy += p.y / world.poses().size();
  }
  for (const Pose2& p : world.poses()) run.spread = std::max(run.spread, std::hypot(p.x - cx, p.y - cy));
  return run;
}

// The asserted runs: 12 foot-bots at random in a 1.2 m x 1.2 m square, occlusion on. Measured (seeds 1-8): no two
// closer than 1 m from 10.3-12.4 s on, all stopped, spread over a disc of radius ~1.7-1.9 m.
constexpr std::uint64_t kDispersionSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8};

TEST(DispersionClosedLoop, TwelveFootBotsSpreadBeyondTheDistanceAndStop) {
  WorldOptions options;
  options.occlusions = true;
  const DispersionParams params = default_dispersion_params();
  for (const std::uint64_t seed : kDispersionSeeds) {
    const DispersionRun run = run_dispersion(params, random_starts(seed, 12, 0.6, 0.25), 40, options);
    std::cout << "seed " << seed << ": dispersed at "
              << (run.dispersed_at ? std::to_string(*run.dispersed_at) + " s" : std::string("never"))
              << ", min distance " << run.final_min_distance << " m, spread " << run.spread << " m\n";
    ASSERT_TRUE(run.dispersed_at.has_value()) << "seed " << seed;
    EXPECT_LE(*run.dispersed_at, 20.0) << "seed " << seed;
    EXPECT_GT(run.final_min_distance, params.distance);
    EXPECT_LT(run.spread, 2.5) << "no robot ran off, seed " << seed;
    EXPECT_EQ(run.final_speed, 0.0) << "stopped, seed " << seed;
  }
}

// Not run by default: times over 20 seeds (SWARM_ROBOTS, SWARM_OCCLUSION).
TEST(DispersionClosedLoopSweep, DISABLED_Times) {
  const int robots = std::getenv("SWARM_ROBOTS") ? std::stoi(std::getenv("SWARM_ROBOTS")) : 12;
  DispersionParams params = default_dispersion_params();
  WorldOptions options;
  options.occlusions = std::getenv("SWARM_OCCLUSION") != nullptr;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto starts = random_starts(seed, robots, 0.6, 0.25);
    const DispersionRun run = run_dispersion(params, starts, 120, options);
    std::cout << "seed " << seed << ": dispersed "
              << (run.dispersed_at ? std::to_string(*run.dispersed_at) : std::string("never")) << " min distance "
              << run.final_min_distance << " speed " << run.final_speed << " spread " << run.spread << "\n";
  }
}

}  // namespace
}  // namespace swarm::agent
