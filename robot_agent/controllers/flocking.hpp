#pragma once
// "flocking": Reynolds' boids on foot-bots. Every foot-bot cruises at cruise_speed and steers toward the sum of
//   alignment   w_alignment  * the mean unit heading of its flockmates (headings broadcast in the motion layout
//                              of rab_protocol.hpp: there is no other way to sense another robot's heading),
//   cohesion    w_cohesion   * (centroid of the flockmates - p) / flock_range,
//   separation  w_separation * sum over flockmates closer than separation of (separation - d) / separation
//                              times the unit vector away from them,
//   goal        w_goal       * the unit vector (goal_x, goal_y), when that is not (0, 0),
//   avoidance   k_avoid      * the push away from proximity readings,
// flockmates being the foot-bots it hears within flock_range. A robot that hears nobody keeps its heading
// (and the goal, if any). Forward speed is cruise_speed times the cosine of the heading error (none while the
// error is over 90 degrees), so a robot turns before it goes. Sends count = the number of flockmates.
#include <map>
#include <memory>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/neighbours.hpp"
#include "robot_agent/controllers/steering.hpp"

namespace swarm::agent {

struct FlockingParams {
  SteeringParams steering;  // max_speed is the cruise speed
  double flock_range = 0;   // m
  double separation = 0;    // m
  double w_alignment = 0;
  double w_cohesion = 0;
  double w_separation = 0;
  double goal_x = 0;  // goal direction, world frame (0, 0 = none)
  double goal_y = 0;
  double w_goal = 0;
  double k_avoid = 0;            // per unit of proximity reading
  double neighbour_timeout = 0;  // s
};

FlockingParams default_flocking_params();
std::vector<ParamInfo> flocking_param_infos();
FlockingParams flocking_params(const std::map<std::string, double>& values);

struct FlockingStatus {
  int flockmates = 0;
  Eigen::Vector2d alignment{0, 0};
  Eigen::Vector2d cohesion{0, 0};
  Eigen::Vector2d separation{0, 0};
  Eigen::Vector2d wanted{0, 0};  // the weighted sum, world frame
  SteeringCommand command;
};

class FlockingController : public FootBotController {
 public:
  FlockingController(const FlockingParams& params, const ControllerContext& context);
  FootBotActions step(const FootBotReadings& readings) override;
  const FlockingStatus& status() const { return status_; }

 private:
  FlockingParams params_;
  int index_;
  StepClock clock_;
  NeighbourTable table_;
  FlockingStatus status_;
};

std::unique_ptr<FootBotController> make_flocking(const std::map<std::string, double>& values,
                                                 const ControllerContext& context);

}  // namespace swarm::agent
