#pragma once
// "spring_damper_line": foot-bots form a straight line with equal spacing d0, decentralised. Each robot uses
// only its own readings (positioning, the 24 proximity sensors, range-and-bearing) and the range-and-bearing
// payloads of the others (protocol in rab_protocol.hpp).
//
// Links ("paired line elements", a chain ordered by index): robot i links to the highest-index foot-bot it
// hears with index < i and the lowest-index one with index > i, within sensing_range. When a robot dies its
// neighbours hear each other and the chain closes the gap. Each link pulls with eq. (14); the forces are summed
// (eq. 16-17), rotated into the robot frame (eq. 18), turned into v_A and beta' (eq. 19) and wheel speeds (eq. 13).
//
// Extensions (not in the thesis; each one off at 0, which gives back the printed law):
//   k_bend   bending stiffness: springs alone hold the spacing but not the angle between links, so a chain at
//            rest stays bent. A robot with two links is pulled toward the midpoint of its neighbours,
//            k_bend (mid - p); each of the two feels half of that the other way (the gradient of a bending
//            energy, so bending forces sum to zero and a folded chain cannot push itself along). A robot
//            applies that reaction only when the middle robot's payload confirms the triple;
//   k_avoid  repulsion from what the proximity sensors see, opposite each reading, proportional to its value;
//   k_gather a robot missing a link on either side (a chain end, or a robot cut off from the rest) is pulled
//            toward a rendezvous point, with at most k_gather newtons: a swarm whose range-and-bearing graph
//            starts disconnected otherwise never joins up. The pull on the two ends of a finished line only
//            shortens it by k_gather / k and centres it on the rendezvous point;
//   neighbour_timeout  a neighbour whose packets stop is kept where it was last heard for this long, so a lost
//            packet does not switch the link to the next index for one tick;
//   rate_filter        low-pass time constant on the measured d/dt(d_ij) of eq. (14);
//   and the drive extensions of spring_damper.hpp (drag, speed, turn-rate and wheel limits).
#include <map>
#include <memory>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"
#include "robot_agent/controllers/spring_damper.hpp"

namespace swarm::agent {

struct LineFormationParams {
  SpringDamperParams drive;
  double sensing_range = 0;  // m, links only to neighbours within this range
  double k_bend = 0;         // N/m
  double k_avoid = 0;        // N per unit of proximity reading
  double k_gather = 0;       // N
  double rendezvous_x = 0;   // m, world frame
  double rendezvous_y = 0;
  double neighbour_timeout = 0;  // s
  double rate_filter = 0;        // s
};

LineFormationParams default_line_formation_params();

// The registry's view of the parameters (names, defaults from default_line_formation_params(), ranges, docs).
std::vector<ParamInfo> line_formation_param_infos();

// The struct from resolved values (missing names keep their defaults), validated: throws ParameterError.
LineFormationParams line_formation_params(const std::map<std::string, double>& values);

// Cross-parameter rules the per-parameter ranges cannot state (sensing_range > d0). Throws ParameterError.
void validate(const LineFormationParams& params);

// What the last step saw and decided, for tests and logs.
struct LineFormationStatus {
  int lower = -1;               // index of the linked neighbour below, -1 if none
  int upper = -1;               // index of the linked neighbour above, -1 if none
  double lower_distance = 0;    // m
  double upper_distance = 0;    // m
  Eigen::Vector2d link_force{0, 0};   // eq. (16)-(17), world frame
  Eigen::Vector2d total_force{0, 0};  // with the extensions, world frame
  DriveCommand command;
};

class LineFormationController : public FootBotController {
 public:
  // Throws ParameterError for an id without a trailing index or invalid parameters.
  LineFormationController(const LineFormationParams& params, const ControllerContext& context);

  FootBotActions step(const FootBotReadings& readings) override;

  const LineFormationStatus& status() const { return status_; }
  int index() const { return index_; }

 private:
  LineFormationParams params_;
  double tick_period_;
  int index_;
  SpringDamperDrive drive_;
  // What is remembered of a foot-bot heard recently, by its index.
  struct NeighbourTrack {
    bool known = false;
    Eigen::Vector2d position{0, 0};  // world frame, where it was last heard
    double distance = 0;             // m, last measured
    double heard_at = 0;             // s, on the controller's clock
    bool has_rate = false;
    double rate = 0;                 // m/s, filtered d/dt of the distance
    rab::ChainView chain;
  };

  bool has_previous_ = false;
  double previous_time_ = 0;  // readings.time of the previous step
  double now_ = 0;            // s, the sum of the steps taken (readings.time need not advance in hand-made input)
  std::map<int, NeighbourTrack> tracks_;
  LineFormationStatus status_;
};

std::unique_ptr<FootBotController> make_line_formation(const std::map<std::string, double>& values,
                                                        const ControllerContext& context);

}  // namespace swarm::agent
