// Closed loop without the world server: "spring_damper_leader" in the fake world of fake_world.hpp. The leader
// fb0 waits while the followers form up around it, then drives at 0.1 m/s; the followers must keep their links
// (to their nearest and second-nearest robots) within 10% of d0 and come along.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <optional>

#include "robot_agent/controllers/leader_following.hpp"
#include "tests/robot_agent/fake_world.hpp"

namespace swarm::agent {
namespace {

using namespace fake;

// The worst |d - d0| / d0 over every follower's two links (to its nearest and second-nearest robot).
double worst_link_error(const std::vector<Pose2>& poses, double d0, std::size_t leader) {
  double worst = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (i == leader) continue;
    std::vector<double> distances;
    for (std::size_t j = 0; j < poses.size(); ++j) {
      if (j != i) distances.push_back(std::hypot(poses[i].x - poses[j].x, poses[i].y - poses[j].y));
    }
    std::sort(distances.begin(), distances.end());
    for (std::size_t k = 0; k < 2 && k < distances.size(); ++k) {
      worst = std::max(worst, std::abs(distances[k] - d0) / d0);
    }
  }
  return worst;
}

ControllerFactory leader_factory(const LeaderFollowingParams& params) {
  return [params](const ControllerContext& context) {
    return std::make_unique<LeaderFollowingController>(params, context);
  };
}

struct LeaderRun {
  std::optional<double> formed_at;  // first time from which the links held until the leader set off
  double worst_while_moving = 0;    // worst link error while the leader moves
  double worst_at = 0;              // s, when
  double leader_travel = 0;         // m
  double followers_travel = 0;      // m, of the followers' centroid
  double closest = 0;
};

LeaderRun run_leader(const LeaderFollowingParams& params, const std::vector<Pose2>& starts, double moving_for,
                     const WorldOptions& options = {}) {
  FakeFootBotWorld world(starts, leader_factory(params), options);
  LeaderRun run;
  const auto followers_centroid = [&] {
    double x = 0, y = 0;
    for (std::size_t i = 1; i < world.poses().size(); ++i) {
      x += world.poses()[i].x;
      y += world.poses()[i].y;
    }
    const double n = static_cast<double>(world.poses().size() - 1);
    return std::make_pair(x / n, y / n);
  };
  const int ticks_before = static_cast<int>(std::lround(params.leader_start / kTick));
  for (int k = 0; k < ticks_before; ++k) {
    world.tick();
    if (worst_link_error(world.poses(), params.drive.d0, 0) >= 0.1) {
      run.formed_at.reset();
    } else if (!run.formed_at) {
      run.formed_at = world.time();
    }
  }
  const Pose2 leader_start = world.poses()[0];
  const auto centroid_start = followers_centroid();
  const int ticks = static_cast<int>(std::lround(moving_for / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    const double error = worst_link_error(world.poses(), params.drive.d0, 0);
    if (error > run.worst_while_moving) {
      run.worst_while_moving = error;
      run.worst_at = world.time();
    }
  }
  run.leader_travel = std::hypot(world.poses()[0].x - leader_start.x, world.poses()[0].y - leader_start.y);
  const auto centroid_end = followers_centroid();
  run.followers_travel =
      std::hypot(centroid_end.first - centroid_start.first, centroid_end.second - centroid_start.second);
  run.closest = world.closest_approach();
  return run;
}

// The asserted runs: 7 foot-bots at random in a 3 m x 3 m square (fb0, the leader, among them), occlusion on.
// The leader waits 30 s, speeds up at 0.01 m/s^2 for 10 s, then drives 60 s at 0.1 m/s. Measured (seeds 1-8):
// formed (every follower's two links within 10% of d0, held until the leader sets off) at 1.6-5.0 s; worst link
// error while the leader moves 2.3-7.9% (set 1) and 1.3-6.3% (set 2), mostly in the first seconds of the ramp;
// the followers' centroid travels 5.7-6.4 m of the leader's 6.5 m (the formation swings round to trail it).
constexpr std::uint64_t kLeaderSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8};
constexpr double kMoving = 70.0;  // s: the 10 s ramp, then 60 s at 0.1 m/s

class LeaderClosedLoop : public ::testing::TestWithParam<int> {};

TEST_P(LeaderClosedLoop, FollowersKeepTheirLinksWhileTheLeaderMoves) {
  LeaderFollowingParams params = default_leader_following_params();
  if (GetParam() == 1) params.drive = table_3_1_set_2_params();
  WorldOptions options;
  options.occlusions = true;
  for (const std::uint64_t seed : kLeaderSeeds) {
    const LeaderRun run = run_leader(params, random_starts(seed, 7, 1.5, 0.3), kMoving, options);
    std::cout << "set " << GetParam() + 1 << " seed " << seed << ": formed at "
              << (run.formed_at ? std::to_string(*run.formed_at) + " s" : std::string("never"))
              << ", worst link error while moving " << 100 * run.worst_while_moving << " % at " << run.worst_at
              << " s, leader travelled " << run.leader_travel << " m, followers " << run.followers_travel << " m\n";
    ASSERT_TRUE(run.formed_at.has_value()) << "seed " << seed;
    EXPECT_LT(*run.formed_at, params.leader_start) << "seed " << seed;
    EXPECT_LT(run.worst_while_moving, 0.1) << "seed " << seed;
    EXPECT_NEAR(run.leader_travel, 0.5 * 0.01 * 10 * 10 + 0.1 * 60, 0.01);
    EXPECT_GT(run.followers_travel, 0.6 * run.leader_travel) << "the followers came along, seed " << seed;
    EXPECT_GT(run.closest, 2 * kBodyRadius) << "bodies touched, seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Table31, LeaderClosedLoop, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return param_info.param == 0 ? std::string("Set1") : std::string("Set2");
                         });

// Seed 2 starts with followers that link only among themselves: without the rejoin pull they stay behind.
TEST(LeaderClosedLoopRejoin, CutOffFollowersRejoinTheLeader) {
  LeaderFollowingParams params = default_leader_following_params();
  const LeaderRun with = run_leader(params, random_starts(2, 7, 1.5, 0.3), kMoving);
  EXPECT_GT(with.followers_travel, 0.6 * with.leader_travel);
  params.k_rejoin = 0;
  const LeaderRun without = run_leader(params, random_starts(2, 7, 1.5, 0.3), kMoving);
  EXPECT_LT(without.followers_travel, 0.1) << "measured 0.004 m";
}

// Not run by default: link errors over 20 seeds (SWARM_ROBOTS, SWARM_HALF, SWARM_FF, SWARM_ACCEL, SWARM_REJOIN,
// SWARM_OCCLUSION).
TEST(LeaderClosedLoopSweep, DISABLED_LinkErrors) {
  const int robots = std::getenv("SWARM_ROBOTS") ? std::stoi(std::getenv("SWARM_ROBOTS")) : 7;
  const double half = std::getenv("SWARM_HALF") ? std::stod(std::getenv("SWARM_HALF")) : 1.5;
  for (int set = 0; set < 2; ++set) {
    LeaderFollowingParams params = default_leader_following_params();
    if (set == 1) params.drive = table_3_1_set_2_params();
    if (const char* t = std::getenv("SWARM_FF")) params.feedforward = std::stod(t);
    if (const char* t = std::getenv("SWARM_ACCEL")) params.leader_accel = std::stod(t);
    if (const char* t = std::getenv("SWARM_REJOIN")) params.k_rejoin = std::stod(t);
    WorldOptions options;
    options.occlusions = std::getenv("SWARM_OCCLUSION") != nullptr;
    int failures = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const LeaderRun run = run_leader(params, random_starts(seed, robots, half, 0.3), kMoving, options);
      const bool ok = run.formed_at && run.worst_while_moving < 0.1;
      failures += !ok;
      std::cout << "set " << set + 1 << " seed " << seed << ": formed "
                << (run.formed_at ? std::to_string(*run.formed_at) : std::string("never")) << " worst at "
                << run.worst_at << " moving " << run.worst_while_moving << " leader " << run.leader_travel
                << " followers " << run.followers_travel << " closest " << run.closest << (ok ? "" : "  FAIL") << "\n";
    }
    std::cout << "set " << set + 1 << ": failures " << failures << "\n";
  }
}

}  // namespace
}  // namespace swarm::agent
