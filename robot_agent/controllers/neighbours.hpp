#pragma once
// What the foot-bot controllers other than the line share: the controller's own clock, and the table of the
// foot-bots it hears by range-and-bearing (protocol in rab_protocol.hpp), with the measured d/dt of each
// distance for the dampers of eq. (14) and a short memory that bridges lost or occluded packets. Only the
// robot's own readings go in: its pose (positioning sensor) and the packets it received.
#include <Eigen/Core>
#include <map>
#include <optional>
#include <vector>

#include "robot_agent/control_interface/readings.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

// The step length and the controller's clock. dt is the time between readings when that is consistent with
// the tick period, the tick period otherwise (hand-made readings whose time does not advance); after a gap
// longer than 10 tick periods (a pause, a restart) `stale` says what is remembered of the neighbours is stale.
class StepClock {
 public:
  explicit StepClock(double tick_period) : tick_period_(tick_period) {}

  struct Step {
    double dt = 0;   // s
    double now = 0;  // s, the sum of the steps taken
    bool stale = false;
  };
  Step advance(double time);

 private:
  double tick_period_;
  bool has_previous_ = false;
  double previous_time_ = 0;
  double now_ = 0;
};

// One foot-bot as the table knows it this step.
struct Neighbour {
  int index = 0;
  double distance = 0;             // m, horizontal, measured (fresh) or from where it was last heard
  double direction = 0;            // rad, world frame, from this robot to it
  Eigen::Vector2d position{0, 0};  // world frame
  double rate = 0;                 // m/s, low-passed d/dt of the distance; 0 until measured twice, 0 if remembered
  bool fresh = false;              // heard this step (false: remembered from an earlier step)
  std::optional<rab::MotionState> motion;  // what its payload says, if it uses the motion layout
};

struct NeighbourTableParams {
  double timeout = 0;      // s, a foot-bot whose packets stop is kept this long (0 = only this step's packets)
  double rate_filter = 0;  // s, time constant of the low-pass on d/dt(distance) (0 = raw differences)
  // A remembered foot-bot whose payload told a velocity is moved on with it (its last known position plus
  // velocity times age) rather than kept where it was heard: a moving formation loses less to a lost packet.
  bool extrapolate = true;
};

class NeighbourTable {
 public:
  NeighbourTable(const NeighbourTableParams& params, int own_index) : params_(params), own_index_(own_index) {}

  // Takes this step's foot-bot packets (other kinds, untagged payloads and this robot's own index are ignored;
  // an index heard twice counts once, the nearer packet) and returns every foot-bot known now, by index:
  // those heard this step and those remembered. step comes from StepClock::advance (a stale step forgets all).
  const std::vector<Neighbour>& update(const std::vector<RabReading>& packets, const Pose2& pose,
                                       const StepClock::Step& step);

  const std::vector<Neighbour>& neighbours() const { return known_; }

 private:
  struct Track {
    Eigen::Vector2d position{0, 0};
    double distance = 0;
    double heard_at = 0;
    bool has_rate = false;
    double rate = 0;
    std::optional<rab::MotionState> motion;
  };
  NeighbourTableParams params_;
  int own_index_;
  std::map<int, Track> tracks_;
  std::vector<Neighbour> known_;
};

// The repulsion from what the 24 proximity sensors see: -gain * sum value_s * (unit vector of sensor s), world
// frame. In the units of `gain` per unit reading (N for the mesh controllers, m/s for the kinematic ones).
Eigen::Vector2d proximity_repulsion(const FootBotReadings& readings, double gain);

// Wraps an angle to (-pi, pi].
double wrap_angle(double angle);

}  // namespace swarm::agent
