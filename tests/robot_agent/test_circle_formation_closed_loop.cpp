// Closed loop without the world server: 12 "spring_damper_circle" controllers in the fake world of
// fake_world.hpp must spread evenly on a circle of radius 2 m from random starts in a 5 m x 5 m square around its
// centre. "On the circle": radius spread (max - min) / mean below 5%, every angular gap within 10% of 30 degrees,
// mean radius within 5% of the target.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <optional>

#include "robot_agent/controllers/circle_formation.hpp"
#include "tests/robot_agent/fake_world.hpp"

namespace swarm::agent {
namespace {

using namespace fake;

struct CircleMetrics {
  double mean_radius = 0;
  double radius_spread = 0;    // (max - min) / mean
  double worst_gap_error = 0;  // fraction of 2 pi / n
};

CircleMetrics circle_metrics(const std::vector<Pose2>& poses, double cx, double cy) {
  CircleMetrics m;
  std::vector<double> angles;
  double lo = 1e9, hi = 0;
  for (const Pose2& p : poses) {
    const double r = std::hypot(p.x - cx, p.y - cy);
    m.mean_radius += r / poses.size();
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    angles.push_back(std::atan2(p.y - cy, p.x - cx));
  }
  m.radius_spread = (hi - lo) / m.mean_radius;
  std::sort(angles.begin(), angles.end());
  const double even = 2 * kPi / angles.size();
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double gap = i + 1 < angles.size() ? angles[i + 1] - angles[i] : angles[0] + 2 * kPi - angles[i];
    m.worst_gap_error = std::max(m.worst_gap_error, std::abs(gap - even) / even);
  }
  return m;
}

bool on_circle(const CircleMetrics& m, double radius) {
  return m.radius_spread < 0.05 && m.worst_gap_error < 0.1 && std::abs(m.mean_radius - radius) < 0.05 * radius;
}

ControllerFactory circle_factory(const CircleFormationParams& params) {
  return [params](const ControllerContext& context) {
    return std::make_unique<CircleFormationController>(params, context);
  };
}

struct CircleRun {
  std::optional<double> converged_at;
  CircleMetrics final_metrics;
  double closest = 0;
};

CircleRun run_circle(const CircleFormationParams& params, const std::vector<Pose2>& starts, double duration,
                     const WorldOptions& options = {}) {
  FakeFootBotWorld world(starts, circle_factory(params), options);
  CircleRun run;
  const int ticks = static_cast<int>(std::lround(duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    const CircleMetrics m = circle_metrics(world.alive_poses(), params.centre_x, params.centre_y);
    if (!on_circle(m, params.radius)) {
      run.converged_at.reset();
    } else if (!run.converged_at) {
      run.converged_at = world.time();
    }
    run.final_metrics = m;
  }
  run.closest = world.closest_approach();
  return run;
}

// Measured (seeds 1-8, occlusion on): set 1 converged at 5.2-20.2 s, set 2 at 5.5-34.1 s, radius spread
// 0.1-0.5%, gap errors below 1% of 30 degrees, with N estimated from the gaps; with count = 12 alike.
constexpr std::uint64_t kCircleSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8};
constexpr double kCircleConverged = 40.0;
constexpr double kCircleDuration = 60.0;

struct CircleCase {
  const char* name;
  int set;       // Table 3.1 set
  double count;  // 0: estimated
};

class CircleClosedLoop : public ::testing::TestWithParam<CircleCase> {};

TEST_P(CircleClosedLoop, TwelveFootBotsSpreadEvenlyOnTheCircle) {
  CircleFormationParams params = default_circle_formation_params();
  if (GetParam().set == 2) params.drive = table_3_1_set_2_params();
  params.count = GetParam().count;
  WorldOptions options;
  options.occlusions = true;
  for (const std::uint64_t seed : kCircleSeeds) {
    const CircleRun run = run_circle(params, random_starts(seed, 12, 2.5, 0.3), kCircleDuration, options);
    const CircleMetrics& m = run.final_metrics;
    std::cout << GetParam().name << " seed " << seed << ": converged at "
              << (run.converged_at ? std::to_string(*run.converged_at) + " s" : std::string("never"))
              << ", mean radius " << m.mean_radius << " m, spread " << 100 * m.radius_spread << " %, worst gap error "
              << 100 * m.worst_gap_error << " %\n";
    ASSERT_TRUE(run.converged_at.has_value()) << "seed " << seed;
    EXPECT_LE(*run.converged_at, kCircleConverged) << "seed " << seed;
    EXPECT_LT(m.radius_spread, 0.05);
    EXPECT_LT(m.worst_gap_error, 0.1);
    EXPECT_NEAR(m.mean_radius, 2.0, 0.1);
    EXPECT_GT(run.closest, 2 * kBodyRadius) << "bodies touched, seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, CircleClosedLoop,
                         ::testing::Values(CircleCase{"Set1Estimated", 1, 0}, CircleCase{"Set2Estimated", 2, 0},
                                           CircleCase{"Set1Count12", 1, 12}),
                         [](const ::testing::TestParamInfo<CircleCase>& param_info) {
                           return std::string(param_info.param.name);
                         });

// With N estimated from the gaps, the ring closes up evenly when a robot dies: 11 gaps of 360/11 degrees.
TEST(CircleClosedLoopFault, RespacesWhenARobotDies) {
  WorldOptions options;
  options.occlusions = true;
  FakeFootBotWorld world(random_starts(1, 12, 2.5, 0.3), circle_factory(default_circle_formation_params()), options);
  world.run_for(40);
  ASSERT_TRUE(on_circle(circle_metrics(world.alive_poses(), 0, 0), 2.0));
  world.kill(5);
  world.run_for(60);
  const CircleMetrics m = circle_metrics(world.alive_poses(), 0, 0);
  EXPECT_LT(m.radius_spread, 0.05);
  EXPECT_LT(m.worst_gap_error, 0.1) << "gaps of 360/11 degrees";
}

// Not run by default: convergence times over 20 seeds (SWARM_COUNT, SWARM_KRADIAL, SWARM_OCCLUSION).
TEST(CircleClosedLoopSweep, DISABLED_ConvergenceTimes) {
  for (int set = 0; set < 2; ++set) {
    CircleFormationParams params = default_circle_formation_params();
    if (set == 1) params.drive = table_3_1_set_2_params();
    if (const char* t = std::getenv("SWARM_COUNT")) params.count = std::stod(t);
    if (const char* t = std::getenv("SWARM_KRADIAL")) params.k_radial = std::stod(t);
    WorldOptions options;
    options.occlusions = std::getenv("SWARM_OCCLUSION") != nullptr;
    int failures = 0;
    double worst = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const CircleRun run = run_circle(params, random_starts(seed, 12, 2.5, 0.3), 200, options);
      const auto& m = run.final_metrics;
      std::cout << "set " << set + 1 << " seed " << seed << ": "
                << (run.converged_at ? std::to_string(*run.converged_at) : std::string("never")) << " radius "
                << m.mean_radius << " spread " << m.radius_spread << " gap error " << m.worst_gap_error << " closest "
                << run.closest << "\n";
      if (!run.converged_at)
        ++failures;
      else
        worst = std::max(worst, *run.converged_at);
    }
    std::cout << "set " << set + 1 << ": failures " << failures << " worst " << worst << "\n";
  }
}

}  // namespace
}  // namespace swarm::agent
