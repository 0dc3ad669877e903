#pragma once
// "eye_bot_circle": eye-bots take off to `altitude`, then spread evenly on a circle of `radius` about
// (centre_x, centre_y) and orbit it counter-clockwise at `orbit_speed`. Decentralised and without assigned
// slots: each eye-bot hears the others by range-and-bearing (protocol in rab_protocol.hpp, kind 1), locates
// them, and speeds up when the gap to the one ahead is larger than the gap to the one behind:
//   v_t = orbit_speed + k_spacing radius (gap_ahead - gap_behind) / 2, clamped to [0, 2 orbit_speed],
// which is a diffusion of the angles around the ring, so the gaps even out (and even out again when one is
// lost). Radially v_r = k_radial (radius - rho). The command is (vx, vy) = v_r e_rho + v_t e_theta.
// A neighbour whose packets stop (dropped, occluded) is still counted for neighbour_timeout, its polar angle
// advancing at the nominal orbit_speed / radius: one lost packet would otherwise double a gap for a tick.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"

namespace swarm::agent {

struct EyeBotCircleParams {
  double altitude = 0;            // m, flight altitude
  double altitude_tolerance = 0;  // m, take-off is done within this of the altitude
  double radius = 0;              // m
  double orbit_speed = 0;         // m/s, tangential, counter-clockwise
  double centre_x = 0;            // m, world frame
  double centre_y = 0;
  double k_spacing = 0;           // 1/s, tangential gain on the gap difference
  double k_radial = 0;            // 1/s, radial gain
  double max_speed = 0;           // m/s, horizontal speed command limit (0 = none)
  double neighbour_timeout = 0;   // s, how long a neighbour whose packets stop is still counted
};

EyeBotCircleParams default_eye_bot_circle_params();
std::vector<ParamInfo> eye_bot_circle_param_infos();
EyeBotCircleParams eye_bot_circle_params(const std::map<std::string, double>& values);

struct EyeBotCircleStatus {
  bool circling = false;   // false while taking off
  double rho = 0;          // m, own distance from the centre
  double theta = 0;        // rad, own polar angle about the centre
  int neighbours = 0;      // eye-bots heard
  double gap_ahead = 0;    // rad, counter-clockwise to the nearest neighbour (2 pi when alone)
  double gap_behind = 0;   // rad, clockwise to the nearest neighbour (2 pi when alone)
  double tangential_speed = 0;  // v_t, m/s
  double radial_speed = 0;      // v_r, m/s
};

class EyeBotCircleController : public EyeBotController {
 public:
  // Throws ParameterError for an id without a trailing index.
  EyeBotCircleController(const EyeBotCircleParams& params, const ControllerContext& context);

  EyeBotActions step(const EyeBotReadings& readings) override;

  const EyeBotCircleStatus& status() const { return status_; }

 private:
  EyeBotActions take_off(const EyeBotReadings& readings);
  EyeBotActions circle(const EyeBotReadings& readings);

  struct NeighbourTrack {
    double angle = 0;     // rad, polar angle about the centre when last heard
    double heard_at = 0;  // s, on the controller's clock
  };

  EyeBotCircleParams params_;
  double tick_period_;
  int index_;
  bool has_previous_ = false;
  double previous_time_ = 0;  // readings.time of the previous step
  double now_ = 0;            // s, the sum of the steps taken
  std::map<int, NeighbourTrack> tracks_;
  bool circling_ = false;
  bool has_take_off_point_ = false;
  double take_off_x_ = 0, take_off_y_ = 0;
  EyeBotCircleStatus status_;
};

std::unique_ptr<EyeBotController> make_eye_bot_circle(const std::map<std::string, double>& values,
                                                       const ControllerContext& context);

}  // namespace swarm::agent
