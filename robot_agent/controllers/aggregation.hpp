#pragma once
// "aggregation": foot-bots gather into one tight cluster. Each moves toward the centroid of the foot-bots it
// hears by range-and-bearing (3 m), at gain (centroid - p), at most max_speed, and stops
//   - when it is within stop_distance of that centroid, or
//   - when it is blocked: the part of its wanted velocity that points at something its proximity sensors see is
//     removed (all of it at a reading of blocked_reading or more, proportionally below), so a robot at the rim
//     of the cluster slides around its neighbours, and it stops once what is left is less than min_progress of
//     what it wanted (it faces its neighbours; sliding on would only jostle them).
// A robot that hears nobody stays where it is. Sends the motion layout of rab_protocol.hpp, count = the number of
// foot-bots it hears (127 at most).
// Occlusion: inside a cluster a robot hears mostly the robots around it; the centroid of those still lies toward
// the cluster, so occlusion slows the gathering but does not stop it.
#include <map>
#include <memory>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/neighbours.hpp"
#include "robot_agent/controllers/steering.hpp"

namespace swarm::agent {

struct AggregationParams {
  SteeringParams steering;
  double gain = 0;               // 1/s, wanted velocity per metre to the centroid
  double stop_distance = 0;      // m
  double blocked_reading = 0;    // proximity reading at which motion toward it is removed entirely
  double min_progress = 0;       // [0, 1], stop when obstacles leave less than this fraction of the wanted speed
  double neighbour_timeout = 0;  // s
};

AggregationParams default_aggregation_params();
std::vector<ParamInfo> aggregation_param_infos();
AggregationParams aggregation_params(const std::map<std::string, double>& values);

// Removes from `velocity` the part that points toward what the proximity sensors see (see above).
Eigen::Vector2d slide_along_obstacles(const Eigen::Vector2d& velocity, const FootBotReadings& readings,
                                      double blocked_reading);

struct AggregationStatus {
  int heard = 0;
  Eigen::Vector2d centroid{0, 0};  // world frame, of the foot-bots heard
  Eigen::Vector2d wanted{0, 0};    // m/s, world frame, after the obstacle rule
  bool stopped = false;
  SteeringCommand command;
};

class AggregationController : public FootBotController {
 public:
  AggregationController(const AggregationParams& params, const ControllerContext& context);
  FootBotActions step(const FootBotReadings& readings) override;
  const AggregationStatus& status() const { return status_; }

 private:
  AggregationParams params_;
  int index_;
  StepClock clock_;
  NeighbourTable table_;
  AggregationStatus status_;
};

std::unique_ptr<FootBotController> make_aggregation(const std::map<std::string, double>& values,
                                                    const ControllerContext& context);

}  // namespace swarm::agent
