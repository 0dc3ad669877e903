#pragma once
// "spring_damper_leader": the second case of the thesis' mesh method (sect. 3.6), leader following. One
// foot-bot, the one whose index is `leader_id`, is the leader: it ignores the springs and drives its own path, the
// velocity (leader_vx, leader_vy) from time leader_start on (until leader_stop, if given), turning on the spot
// toward that heading before it starts and speeding up (and slowing down to the stop) at leader_accel: a leader
// that jumps to full speed jerks its links through their dampers (2 starts in 20 then overstretched a link by
// more than 10% in the closed-loop sweep; at 0.01 m/s^2 none did).
// Every other foot-bot is a follower: it links to its nearest and second-nearest foot-bots heard by
// range-and-bearing (within sensing_range), whoever they are, with the law of eq. (14) at rest length d0, and
// drives with eqs. (16)-(19), (13). The moving leader stretches its links, the followers it pulls stretch theirs,
// and the formation follows.
// Every robot sends the motion layout of rab_protocol.hpp: its heading, its commanded velocity, and count = its hop
// count to the leader along the links: 0 for the leader, 1 + the smaller of its two links' hop counts for a
// follower, kLostHops when that reaches kLostHops (the follower's links do not lead to the leader).
//
// Extensions (each off at 0):
//   feedforward  eq. (19)'s drag extension slows every follower by drag v_A, so a formation moving at v needs
//                a standing stretch of (2 m_w + m_r) drag v / k on each link to keep up, and more where
//                followers pull followers. A follower adds the force (2 m_w + m_r) drag feedforward v_ref,
//                v_ref the mean of the velocities its two linked robots broadcast: at feedforward 1 (the
//                default) the drag of a formation moving as one is cancelled exactly, and the velocities
//                converge to the leader's (its velocity is the only fixed one), so a formation at rest stays at
//                rest; a group cut off from the leader could drift, which k_rejoin ends. Below 1 a leaderless
//                group comes to rest in 1 / (drag (1 - feedforward)) s, but every link keeps a standing stretch
//                of (1 - feedforward) of the above (sweep, 20 starts, set 1: feedforward 0 / 0.5 / 0.9 / 1
//                overstretched a link beyond 10% in 7 / 1 / 1 / 0 of them);
//   k_rejoin     nearest-two links need not reach the leader: from random starts a few followers often link
//                only among themselves (three robots that are each other's nearest) and stay behind. Their hop
//                counts then climb to kLostHops within kLostHops ticks (counting to "infinity"), and such a lost
//                follower is pulled, with k_rejoin newtons, toward the nearest robot it hears that is not lost;
//                the whole lost group moves until one of its robots links to the leader's group;
//   k_avoid      repulsion from proximity readings (followers); the leader slows down as its front sensors
//                (within 45 degrees of its heading) see something, to a stop at reading 1;
//   neighbour_timeout, rate_filter, and the drive extensions of spring_damper.hpp.
// The leader's path is a straight line at constant velocity; waypoints are not supported.
#include <map>
#include <memory>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/neighbours.hpp"
#include "robot_agent/controllers/spring_damper.hpp"
#include "robot_agent/controllers/steering.hpp"

namespace swarm::agent {

// The hop count at which a follower counts itself cut off from the leader (chains are shorter than this).
constexpr int kLostHops = 16;

struct LeaderFollowingParams {
  SpringDamperParams drive;
  double sensing_range = 0;  // m, followers link only within this
  double leader_id = 0;      // index of the leader
  double leader_vx = 0;      // m/s, world frame, the leader's path velocity
  double leader_vy = 0;
  double leader_start = 0;       // s, the leader sets off at this time
  double leader_stop = 0;        // s, and stops at this one (0 = never)
  double leader_accel = 0;       // m/s^2, its speed ramps up and down at this (0 = steps)
  double leader_turn_gain = 0;   // 1/s, the leader's yaw rate per rad of heading error
  double feedforward = 0;        // [0, 1]
  double k_rejoin = 0;           // N
  double k_avoid = 0;            // N per unit of proximity reading
  double neighbour_timeout = 0;  // s
  double rate_filter = 0;        // s
};

LeaderFollowingParams default_leader_following_params();
std::vector<ParamInfo> leader_following_param_infos();
void validate(const LeaderFollowingParams& params);
LeaderFollowingParams leader_following_params(const std::map<std::string, double>& values);

struct LeaderFollowingStatus {
  bool leader = false;
  int hops = kLostHops;                      // to the leader along the links (0 for the leader)
  std::vector<int> links;                    // the nearest and second-nearest foot-bots (followers)
  std::vector<double> link_lengths;          // m
  Eigen::Vector2d reference_velocity{0, 0};  // v_ref, m/s
  Eigen::Vector2d total_force{0, 0};
  BodyVelocity velocity;   // what was commanded
  bool rejoining = false;  // lost, and pulled toward a robot that is not
};

class LeaderFollowingController : public FootBotController {
 public:
  LeaderFollowingController(const LeaderFollowingParams& params, const ControllerContext& context);
  FootBotActions step(const FootBotReadings& readings) override;
  const LeaderFollowingStatus& status() const { return status_; }

 private:
  BodyVelocity lead(const FootBotReadings& readings, double now);
  BodyVelocity follow(const FootBotReadings& readings, const std::vector<Neighbour>& known, double dt);

  LeaderFollowingParams params_;
  int index_;
  bool leader_;
  StepClock clock_;
  NeighbourTable table_;
  SpringDamperDrive drive_;
  LeaderFollowingStatus status_;
};

std::unique_ptr<FootBotController> make_leader_following(const std::map<std::string, double>& values,
                                                         const ControllerContext& context);

}  // namespace swarm::agent
