#pragma once
// "dispersion": foot-bots spread out until no two are closer than `distance`. Each moves away from every
// foot-bot it hears (range-and-bearing) within `distance`, with the wanted velocity
//   gain * sum_j (distance - d_j) (p - p_j) / d_j        (at least min_speed while any is that close)
// and stops as soon as every foot-bot it hears is beyond `distance`. It drives forwards or backwards, whichever
// needs less turning, and walls and other obstacles its proximity sensors see push it away
// (k_avoid m/s per unit reading), so it slides along a wall rather than into it.
// Sends the motion layout of rab_protocol.hpp, count = the number of foot-bots within `distance`.
// Occlusion: a foot-bot hidden behind another is farther than the one hiding it, so the robot that stopped
// because everyone it hears is beyond `distance` has no hidden neighbour within it either (up to body sizes).
#include <map>
#include <memory>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/neighbours.hpp"
#include "robot_agent/controllers/steering.hpp"

namespace swarm::agent {

struct DispersionParams {
  SteeringParams steering;       // allow_reverse is always on
  double distance = 0;           // m
  double gain = 0;               // 1/s
  double min_speed = 0;          // m/s
  double k_avoid = 0;            // m/s per unit of proximity reading
  double neighbour_timeout = 0;  // s
};

DispersionParams default_dispersion_params();
std::vector<ParamInfo> dispersion_param_infos();
DispersionParams dispersion_params(const std::map<std::string, double>& values);

struct DispersionStatus {
  int too_close = 0;             // foot-bots heard within `distance`
  Eigen::Vector2d wanted{0, 0};  // m/s, world frame
  SteeringCommand command;
};

class DispersionController : public FootBotController {
 public:
  DispersionController(const DispersionParams& params, const ControllerContext& context);
  FootBotActions step(const FootBotReadings& readings) override;
  const DispersionStatus& status() const { return status_; }

 private:
  DispersionParams params_;
  int index_;
  StepClock clock_;
  NeighbourTable table_;
  DispersionStatus status_;
};

std::unique_ptr<FootBotController> make_dispersion(const std::map<std::string, double>& values,
                                                   const ControllerContext& context);

}  // namespace swarm::agent
