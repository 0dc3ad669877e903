#pragma once
// "spring_damper_circle": foot-bots spread evenly on a circle of `radius` about (centre_x, centre_y) with the
// spring-damper mesh. Each foot-bot
//   - is pulled to the circle by a radial spring, k_radial (radius - rho) along the outward radius;
//   - links to its two angular neighbours, the foot-bots it hears (range-and-bearing) that are next to it
//     counter-clockwise and clockwise by polar angle about the centre, with the law of eq. (14) and the rest
//     length of the chord between equally spaced robots, 2 radius sin(pi / N);
//   and drives with eqs. (16)-(19), (13) as the other mesh controllers.
// N: `count` when it is given (> 0). With count = 0 (the default) each robot estimates N from its own two
// angular gaps, N = 2 pi / ((gap_ahead + gap_behind) / 2), i.e. the rest length is 2 radius
// sin((gap_ahead + gap_behind) / 4): a link is stretched when its gap is wider than the robot's other gap and
// compressed when narrower, so the gaps even out, and they even out again when a robot is lost or added, with
// no index or head count to agree on. A known `count` is the thesis' fixed rest length; with it a lost robot
// leaves the ring too short and it settles compressed, evenly spaced but a little wider.
// Sends the motion layout of rab_protocol.hpp with count = its estimate of N (127 at most).
//
// Extensions: k_avoid (proximity), neighbour_timeout, rate_filter and the drive extensions of spring_damper.hpp.
// Range-and-bearing occlusion: neighbours on the circle see each other along a chord, which no other robot on
// the circle cuts; robots still crossing the circle's inside may hide a neighbour for a while.
#include <map>
#include <memory>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/neighbours.hpp"
#include "robot_agent/controllers/spring_damper.hpp"

namespace swarm::agent {

struct CircleFormationParams {
  SpringDamperParams drive;  // d0 unused: the rest length is the chord
  double radius = 0;         // m
  double centre_x = 0;       // m, world frame
  double centre_y = 0;
  double count = 0;              // N (0 = estimated from the robot's own angular gaps)
  double k_radial = 0;           // N/m
  double k_avoid = 0;            // N per unit of proximity reading
  double neighbour_timeout = 0;  // s
  double rate_filter = 0;        // s
};

CircleFormationParams default_circle_formation_params();
std::vector<ParamInfo> circle_formation_param_infos();
CircleFormationParams circle_formation_params(const std::map<std::string, double>& values);

struct CircleFormationStatus {
  double rho = 0;          // m, own distance from the centre
  double theta = 0;        // rad, own polar angle
  int ahead = -1;          // index of the counter-clockwise neighbour, -1 if none
  int behind = -1;         // index of the clockwise neighbour, -1 if none
  double gap_ahead = 0;    // rad
  double gap_behind = 0;   // rad
  double rest_length = 0;  // m, the chord the links pull toward
  double count = 0;        // N used for the rest length (estimated or given)
  Eigen::Vector2d total_force{0, 0};
  DriveCommand command;
};

class CircleFormationController : public FootBotController {
 public:
  CircleFormationController(const CircleFormationParams& params, const ControllerContext& context);
  FootBotActions step(const FootBotReadings& readings) override;
  const CircleFormationStatus& status() const { return status_; }

 private:
  CircleFormationParams params_;
  int index_;
  StepClock clock_;
  NeighbourTable table_;
  SpringDamperDrive drive_;
  CircleFormationStatus status_;
};

std::unique_ptr<FootBotController> make_circle_formation(const std::map<std::string, double>& values,
                                                         const ControllerContext& context);

}  // namespace swarm::agent
