// "spring_damper_leader" as a pure unit: the leader's path, the followers' two links, hop counts, the
// feed-forward and the rejoin pull.
#include <gtest/gtest.h>

#include "robot_agent/controllers/leader_following.hpp"
#include "tests/robot_agent/behaviour_test_util.hpp"

namespace swarm::agent {
namespace {

using namespace testing_util;

LeaderFollowingParams springs_only() {
  LeaderFollowingParams params = default_leader_following_params();
  params.k_avoid = 0;
  params.k_rejoin = 0;
  params.feedforward = 0;
  params.neighbour_timeout = 0;
  params.rate_filter = 0;
  return params;
}

rab::MotionState told(double vx, double vy, int hops) { return {0, vx, vy, hops}; }

TEST(LeaderFollowing, LeaderTurnsTowardItsPathThenRampsUp) {
  LeaderFollowingParams params = springs_only();
  params.leader_vx = 0;
  params.leader_vy = 0.1;
  params.leader_start = 10;
  params.leader_accel = 0.01;
  LeaderFollowingController leader(params, context_for("fb0"));
  // Before the start, facing +x: turns on the spot (beta' = 2 * pi / 2, clamped to 3 rad/s), counter-clockwise.
  FootBotActions actions = leader.step(at({0, 0, 0}, 0.0));
  EXPECT_TRUE(leader.status().leader);
  EXPECT_EQ(leader.status().hops, 0);
  EXPECT_EQ(leader.status().velocity.speed, 0.0);
  EXPECT_NEAR(leader.status().velocity.yaw_rate, 3.0, 1e-12);
  EXPECT_NEAR(actions.right_wheel_speed, 3.0 * 0.058 / 0.032, 1e-9);
  EXPECT_NEAR(actions.left_wheel_speed, -3.0 * 0.058 / 0.032, 1e-9);
  // 5 s after the start, aligned: 0.01 m/s^2 * 5 s.
  actions = leader.step(at({0, 0, kPi / 2}, 15.0));
  EXPECT_NEAR(leader.status().velocity.speed, 0.05, 1e-12);
  EXPECT_NEAR(leader.status().velocity.yaw_rate, 0.0, 1e-12);
  // Full speed later; it tells its velocity and hop count 0.
  actions = leader.step(at({0, 0, kPi / 2}, 40.0));
  EXPECT_NEAR(leader.status().velocity.speed, 0.1, 1e-12);
  const auto motion = rab::decode_motion(actions.rab_data);
  ASSERT_TRUE(motion.has_value());
  EXPECT_NEAR(motion->vy, 0.1, 1e-3);
  EXPECT_EQ(motion->count, 0);
  // Its springs are ignored: a neighbour pulling on it changes nothing.
  FootBotReadings readings = at({0, 0, kPi / 2}, 40.1);
  readings.rab = {packet_from(1, 3, 0, {0, 0, kPi / 2})};
  leader.step(readings);
  EXPECT_NEAR(leader.status().velocity.speed, 0.1, 1e-12);
  EXPECT_TRUE(leader.status().links.empty());
}

TEST(LeaderFollowing, LeaderSlowsForWhatIsAhead) {
  LeaderFollowingParams params = springs_only();
  params.leader_start = 0;
  params.leader_accel = 0;
  LeaderFollowingController leader(params, context_for("fb0"));
  FootBotReadings readings = at({0, 0, 0}, 1.0);
  readings.proximity[0].value = 0.75;  // 7.5 degrees left of the heading
  leader.step(readings);
  EXPECT_NEAR(leader.status().velocity.speed, 0.1 * 0.25, 1e-12);
}

TEST(LeaderFollowing, FollowerLinksToItsNearestTwo) {
  LeaderFollowingController follower(springs_only(), context_for("fb3"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  readings.rab = {packet_from(0, 1.2, 0, me, told(0, 0, 0)), packet_from(1, 0, 1.5, me, told(0, 0, 2)),
                  packet_from(2, -0.8, 0, me, told(0, 0, 4))};
  follower.step(readings);
  const LeaderFollowingStatus& status = follower.status();
  ASSERT_EQ(status.links.size(), 2u);
  EXPECT_EQ(status.links[0], 2);  // 0.8 m
  EXPECT_EQ(status.links[1], 0);  // 1.2 m; fb1 at 1.5 m is third
  EXPECT_EQ(status.hops, 1);      // through the leader
  // eq. (14): fb2 compressed by 0.2 pushes +x with 1.4 N, fb0 stretched by 0.2 pulls +x with 1.4 N.
  EXPECT_NEAR(status.total_force.x(), 2.8, 1e-12);
  EXPECT_NEAR(status.total_force.y(), 0.0, 1e-12);
  EXPECT_NEAR(status.velocity.speed, 0.3, 1e-12);  // 0.1 s * 2.8 N / 0.5 kg = 0.56 m/s, over max_speed
}

TEST(LeaderFollowing, HopCountsAndFeedForward) {
  LeaderFollowingParams params = springs_only();
  params.feedforward = 1.0;
  LeaderFollowingController follower(params, context_for("fb3"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  // Both links at rest, both telling (0.1, 0) m/s, hop counts 3 and 5.
  readings.rab = {packet_from(1, 0, 1, me, told(0.1, 0, 3)), packet_from(2, 0, -1, me, told(0.1, 0, 5))};
  follower.step(readings);
  EXPECT_EQ(follower.status().hops, 4);
  EXPECT_NEAR(follower.status().reference_velocity.x(), 0.1, 1e-12);
  // (2 m_w + m_r) drag feedforward v_ref = 0.5 * 4 * 1 * 0.1 = 0.2 N: the drag at 0.1 m/s, cancelled.
  EXPECT_NEAR(follower.status().total_force.x(), 0.2, 1e-12);
  // Links without the motion layout say nothing of the leader: lost.
  LeaderFollowingController deaf(params, context_for("fb3"));
  readings.rab = {packet_from(1, 0, 1, me), packet_from(2, 0, -1, me)};
  deaf.step(readings);
  EXPECT_EQ(deaf.status().hops, kLostHops);
  EXPECT_EQ(rab::decode_motion(deaf.step(readings).rab_data)->count, kLostHops);
}

TEST(LeaderFollowing, LostFollowerRejoins) {
  LeaderFollowingParams params = springs_only();
  params.k_rejoin = 0.5;
  LeaderFollowingController follower(params, context_for("fb3"));
  const Pose2 me{0, 0, 0};
  FootBotReadings readings = at(me);
  // Its two nearest are lost too; fb5, farther, is connected (hop count 2).
  readings.rab = {packet_from(1, 0, 1, me, told(0, 0, kLostHops)), packet_from(2, 0, -1, me, told(0, 0, kLostHops)),
                  packet_from(5, 2.5, 0, me, told(0, 0, 2))};
  follower.step(readings);
  EXPECT_TRUE(follower.status().rejoining);
  EXPECT_NEAR(follower.status().total_force.x(), 0.5, 1e-12);
  EXPECT_NEAR(follower.status().total_force.y(), 0.0, 1e-12);
}

TEST(LeaderFollowing, SensingRangeAboveD0) {
  LeaderFollowingParams params = default_leader_following_params();
  params.sensing_range = 0.9;
  EXPECT_THROW(validate(params), ParameterError);
}

}  // namespace
}  // namespace swarm::agent
