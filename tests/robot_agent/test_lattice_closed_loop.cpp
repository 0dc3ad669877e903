// Closed loop without the world server: 19 "spring_damper_lattice" controllers in the fake world of
// fake_world.hpp must form a triangular (hexagonal) lattice from random starts. "In lattice": the link graph
// (pairs closer than SR = 1.2 d0) is connected, every robot has at least 2 links, the mean link is within 10% of
// d0 and the RMS link error below 0.1 d0.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <optional>
#include <random>

#include "robot_agent/controllers/lattice.hpp"
#include "tests/robot_agent/fake_world.hpp"

namespace swarm::agent {
namespace {

using namespace fake;

struct LatticeMetrics {
  double mean_link = 0;       // m
  double rms_link_error = 0;  // m
  int min_links = 0;
  int links = 0;
  int triangles = 0;  // 3-cliques of the link graph (a 19-robot hexagon has 24)
  bool connected = false;
  std::vector<int> degree;
};

LatticeMetrics lattice_metrics(const std::vector<Pose2>& poses, double d0, double sensing_range) {
  LatticeMetrics m;
  const auto pairs = pairs_within(poses, sensing_range);
  m.degree.assign(poses.size(), 0);
  double sum = 0, squares = 0;
  for (const auto& [i, j] : pairs) {
    const double d = std::hypot(poses[i].x - poses[j].x, poses[i].y - poses[j].y);
    sum += d;
    squares += (d - d0) * (d - d0);
    ++m.degree[i];
    ++m.degree[j];
  }
  m.links = static_cast<int>(pairs.size());
  m.mean_link = pairs.empty() ? 0 : sum / pairs.size();
  m.rms_link_error = pairs.empty() ? 1e9 : std::sqrt(squares / pairs.size());
  m.min_links = *std::min_element(m.degree.begin(), m.degree.end());
  m.connected = fake::connected(poses, sensing_range);
  std::vector<std::vector<bool>> linked(poses.size(), std::vector<bool>(poses.size(), false));
  for (const auto& [i, j] : pairs) linked[i][j] = linked[j][i] = true;
  for (const auto& [i, j] : pairs) {
    for (std::size_t k = j + 1; k < poses.size(); ++k) m.triangles += linked[i][k] && linked[j][k];
  }
  return m;
}

bool in_lattice(const LatticeMetrics& m, double d0) {
  return m.connected && m.min_links >= 2 && std::abs(m.mean_link - d0) < 0.1 * d0 && m.rms_link_error < 0.1 * d0;
}

ControllerFactory lattice_factory(const LatticeParams& params) {
  return [params](const ControllerContext& context) { return std::make_unique<LatticeController>(params, context); };
}

struct LatticeRun {
  std::optional<double> converged_at;
  LatticeMetrics final_metrics;
  double closest = 0;
};

LatticeRun run_lattice(const LatticeParams& params, const std::vector<Pose2>& starts, double duration,
                       const WorldOptions& options = {}) {
  FakeFootBotWorld world(starts, lattice_factory(params), options);
  LatticeRun run;
  const int ticks = static_cast<int>(std::lround(duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    const LatticeMetrics m = lattice_metrics(world.alive_poses(), params.drive.d0, params.sensing_range);
    if (!in_lattice(m, params.drive.d0)) {
      run.converged_at.reset();
    } else if (!run.converged_at) {
      run.converged_at = world.time();
    }
    run.final_metrics = m;
  }
  run.closest = world.closest_approach();
  return run;
}

// The asserted runs: random starts in a 6 m x 6 m square (about twice the finished lattice's area), range-and-
// bearing occlusion on as in the world. Measured (seeds 1-8, occlusion on): set 1 converged at 13.6-86.9 s
// (median ~20 s), set 2 at 13.3-73.0 s; finished lattices have mean link 0.98 d0 (set 1) / 0.99 d0 (set 2), RMS
// link error 0.017-0.059 d0 (set 1) / 0.008-0.029 d0 (set 2), 38-41 of a perfect hexagon's 42 links and 19-23 of
// its 24 triangles (the rest are square or rhombic defects, which are at rest too).
constexpr std::uint64_t kLatticeSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8};
constexpr double kLatticeConverged = 100.0;  // s, converged by then and held to kLatticeDuration
constexpr double kLatticeDuration = 150.0;

class LatticeClosedLoop : public ::testing::TestWithParam<int> {};

TEST_P(LatticeClosedLoop, NineteenFootBotsFormATriangularLattice) {
  LatticeParams params = default_lattice_params();
  if (GetParam() == 1) params.drive = table_3_1_set_2_params();
  WorldOptions options;
  options.occlusions = true;
  for (const std::uint64_t seed : kLatticeSeeds) {
    const LatticeRun run = run_lattice(params, random_starts(seed, 19, 3.0, 0.3), kLatticeDuration, options);
    const LatticeMetrics& m = run.final_metrics;
    std::cout << "set " << GetParam() + 1 << " seed " << seed << ": converged at "
              << (run.converged_at ? std::to_string(*run.converged_at) + " s" : std::string("never")) << ", mean link "
              << m.mean_link << " m, rms error " << m.rms_link_error << " m, " << m.links << " links, " << m.triangles
              << " triangles, fewest links " << m.min_links << "\n";
    ASSERT_TRUE(run.converged_at.has_value()) << "seed " << seed;
    EXPECT_LE(*run.converged_at, kLatticeConverged) << "seed " << seed;
    EXPECT_TRUE(m.connected) << "seed " << seed;
    EXPECT_GE(m.min_links, 2) << "seed " << seed;
    EXPECT_NEAR(m.mean_link, 1.0, 0.1) << "seed " << seed;
    EXPECT_LT(m.rms_link_error, 0.1) << "seed " << seed;
    EXPECT_GE(m.triangles, 18) << "mostly triangles, seed " << seed;
    EXPECT_GT(run.closest, 2 * kBodyRadius) << "bodies touched, seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Table31, LatticeClosedLoop, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return param_info.param == 0 ? std::string("Set1") : std::string("Set2");
                         });

// The pure thesis law (no aggregation, no avoidance) from a perfect 19-robot hexagon whose sites are displaced by
// up to 0.15 d0: every site within SR of its first neighbours only, and the mesh relaxes to the exact lattice.
TEST(LatticeClosedLoopPureLaw, PerturbedHexagonRelaxesToTheLattice) {
  std::vector<Pose2> starts;
  std::mt19937_64 rng(7);
  for (int q = -2; q <= 2; ++q) {
    for (int r = -2; r <= 2; ++r) {
      if (std::abs(q + r) > 2) continue;
      const double x = q + 0.5 * r, y = r * std::sqrt(3.0) / 2;
      starts.push_back({x + 0.15 * (2 * uniform(rng) - 1) / std::sqrt(2.0),
                        y + 0.15 * (2 * uniform(rng) - 1) / std::sqrt(2.0), -kPi + 2 * kPi * uniform(rng)});
    }
  }
  ASSERT_EQ(starts.size(), 19u);
  LatticeParams params = default_lattice_params();
  params.k_aggregate = 0;
  params.k_avoid = 0;
  const LatticeRun run = run_lattice(params, starts, 60);
  const LatticeMetrics& m = run.final_metrics;
  EXPECT_EQ(m.links, 42);
  EXPECT_EQ(m.triangles, 24);
  EXPECT_LT(m.rms_link_error, 0.01);
  EXPECT_NEAR(m.mean_link, 1.0, 0.01);
  ASSERT_TRUE(run.converged_at.has_value());
  EXPECT_LE(*run.converged_at, 5.0);  // measured 0.1 s: the displaced start is already within 10%
}

// Two robots 2 m apart (beyond SR) are left where they are by the pure law; the aggregation extension joins them
// and the link then holds them at d0 (less the pull's k_aggregate / k).
TEST(LatticeClosedLoopAggregation, JoinsRobotsBeyondSensingRange) {
  const std::vector<Pose2> starts{{-1, 0, 0}, {1, 0, kPi / 2}};
  LatticeParams pure = default_lattice_params();
  pure.k_aggregate = 0;
  FakeFootBotWorld alone(starts, lattice_factory(pure));
  alone.run_for(30);
  EXPECT_EQ(alone.poses()[0].x, -1.0);
  EXPECT_EQ(alone.poses()[1].x, 1.0);
  FakeFootBotWorld joined(starts, lattice_factory(default_lattice_params()));
  joined.run_for(60);
  const double d = std::hypot(joined.poses()[0].x - joined.poses()[1].x, joined.poses()[0].y - joined.poses()[1].y);
  EXPECT_NEAR(d, 1.0 - 0.2 / 7, 0.02);
}

// Same starts, same trajectories.
TEST(LatticeClosedLoopDeterminism, SameStartsGiveTheSameTrajectory) {
  FakeFootBotWorld a(random_starts(3, 19, 3.0, 0.3), lattice_factory(default_lattice_params()));
  FakeFootBotWorld b(random_starts(3, 19, 3.0, 0.3), lattice_factory(default_lattice_params()));
  a.run_for(20);
  b.run_for(20);
  for (std::size_t i = 0; i < a.poses().size(); ++i) {
    EXPECT_EQ(a.poses()[i].x, b.poses()[i].x);
    EXPECT_EQ(a.poses()[i].y, b.poses()[i].y);
    EXPECT_EQ(a.poses()[i].yaw, b.poses()[i].yaw);
  }
}

// Not run by default: convergence times over 20 seeds for tuning (--gtest_also_run_disabled_tests); SWARM_HALF,
// SWARM_OCCLUSION, SWARM_KAGG, SWARM_AGG_BELOW, SWARM_DRAG override the set-up.
TEST(LatticeClosedLoopSweep, DISABLED_ConvergenceTimes) {
  const char* half_text = std::getenv("SWARM_HALF");
  const double half = half_text ? std::stod(half_text) : 3.0;
  const char* occ = std::getenv("SWARM_OCCLUSION");
  for (int set = 0; set < 2; ++set) {
    LatticeParams params = default_lattice_params();
    if (set == 1) params.drive = table_3_1_set_2_params();
    if (const char* t = std::getenv("SWARM_KAGG")) params.k_aggregate = std::stod(t);
    if (const char* t = std::getenv("SWARM_AGG_BELOW")) params.aggregate_below = std::stod(t);
    if (const char* t = std::getenv("SWARM_DRAG")) params.drive.drag = std::stod(t);
    WorldOptions options;
    options.occlusions = occ != nullptr;
    int failures = 0;
    double worst = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      options.impairments.seed = seed;
      const LatticeRun run = run_lattice(params, random_starts(seed, 19, half, 0.3), 200, options);
      if (run.converged_at) worst = std::max(worst, *run.converged_at);
      const auto& m = run.final_metrics;
      std::cout << "set " << set + 1 << " seed " << seed << ": "
                << (run.converged_at ? std::to_string(*run.converged_at) : std::string("never")) << " mean "
                << m.mean_link << " rms " << m.rms_link_error << " min links " << m.min_links << " links " << m.links
                << " triangles " << m.triangles << (m.connected ? "" : " DISCONNECTED") << " closest " << run.closest
                << "\n";
      if (!run.converged_at) ++failures;
    }
    std::cout << "set " << set + 1 << ": failures " << failures << " worst " << worst << "\n";
  }
}

}  // namespace
}  // namespace swarm::agent
