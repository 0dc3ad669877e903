#pragma once
// "spring_damper_lattice": the thesis' nearest-neighbour mesh (sect. 3.8) as printed. Every foot-bot links to
// every foot-bot it hears within the sensing range SR, d0 < SR < d0 sqrt(3) (eq. 15; SR = 1.2 d0 as the thesis
// suggests), each link pulls with eq. (14), the forces are summed (eqs. 16-17), rotated into the robot frame
// (eq. 18) and turned into v_A, beta' (eq. 19) and wheel speeds (eq. 13). Springs at rest length d0 between
// nearest neighbours only (second neighbours of a triangular lattice are d0 sqrt(3) away, beyond SR) make the
// equilateral-triangle (hexagonal) lattice the mesh's rest state. Decentralised: the robot's own pose and the
// range-and-bearing packets it receives, nothing else; it sends the motion layout of rab_protocol.hpp with
// count = its number of links.
//
// Extensions (not in the thesis; each one off at 0, which gives back the printed law):
//   k_aggregate      robots that start farther apart than SR have no link and the pure law leaves them where
//                    they are. A robot with fewer than `aggregate_below` links is pulled toward the centroid of
//                    every foot-bot it hears (range-and-bearing reaches 3 m, beyond SR): linear within 1 m, at
//                    most k_aggregate newtons. The default threshold 6 (fewer than a full ring of neighbours)
//                    makes the pull act on the border of the mesh, like a surface tension: it joins separate
//                    clusters and folds floppy squares of the mesh into triangles, and compresses the border
//                    links by about k_aggregate / k (2.9% at the defaults). Closed-loop sweep (19 robots from a
//                    6 m x 6 m square, 20 seeds, set 1, occlusion): k_aggregate 0.1 / 0.2 / 0.3 N converge in at
//                    most 162 / 87 / 27 s to an RMS link error of ~1% / 2-6% / 3-7% of d0; aggregate_below 2 (the
//                    near-isolated robots only) leaves separate clusters in 4 of 20 starts;
//   k_avoid          repulsion from what the proximity sensors see (N per unit reading);
//   neighbour_timeout, rate_filter, and the drive extensions of spring_damper.hpp (drag, limits).
//
// Range-and-bearing occlusion (on by default in the world) does not cut the links of a finished lattice: the
// segment between two nearest neighbours passes no closer than d0 sqrt(3) / 2 to any other lattice site, far
// more than a body radius. It hides far robots behind near ones, which only changes the centroid the
// aggregation term aims at, and links of a mesh still forming, for a tick or two (neighbour_timeout bridges
// those).
#include <map>
#include <memory>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/neighbours.hpp"
#include "robot_agent/controllers/spring_damper.hpp"

namespace swarm::agent {

struct LatticeParams {
  SpringDamperParams drive;
  double sensing_range = 0;      // m, SR of eq. (15): d0 < SR < d0 sqrt(3)
  double k_aggregate = 0;        // N
  double aggregate_below = 0;    // links; the aggregation pull acts on robots with fewer links than this
  double k_avoid = 0;            // N per unit of proximity reading
  double neighbour_timeout = 0;  // s
  double rate_filter = 0;        // s
};

LatticeParams default_lattice_params();
std::vector<ParamInfo> lattice_param_infos();
// Throws ParameterError unless d0 < sensing_range < d0 sqrt(3).
void validate(const LatticeParams& params);
LatticeParams lattice_params(const std::map<std::string, double>& values);

struct LatticeStatus {
  std::vector<int> links;             // indices of the linked foot-bots
  std::vector<double> link_lengths;   // m, the same order
  int heard = 0;                      // foot-bots known (heard or remembered), any range
  Eigen::Vector2d link_force{0, 0};   // eqs. (16)-(17), world frame
  Eigen::Vector2d total_force{0, 0};  // with the extensions
  DriveCommand command;
};

class LatticeController : public FootBotController {
 public:
  LatticeController(const LatticeParams& params, const ControllerContext& context);
  FootBotActions step(const FootBotReadings& readings) override;
  const LatticeStatus& status() const { return status_; }

 private:
  LatticeParams params_;
  int index_;
  StepClock clock_;
  NeighbourTable table_;
  SpringDamperDrive drive_;
  LatticeStatus status_;
};

std::unique_ptr<FootBotController> make_lattice(const std::map<std::string, double>& values,
                                                const ControllerContext& context);

}  // namespace swarm::agent
