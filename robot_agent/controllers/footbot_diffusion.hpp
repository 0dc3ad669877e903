#pragma once
// "footbot_diffusion": ARGoS' example obstacle-avoiding random walk (examples/controllers/footbot_diffusion),
// the workload ARGoS is benchmarked on. Each tick: the mean of the 24 proximity vectors (value_i, angle_i);
// go straight when its angle is within [-alpha, alpha] and its length is below delta, else turn away from it by
// stopping the wheel on the far side (obstacle to the left, angle > 0: the right wheel stops and the robot turns
// clockwise). As in ARGoS, an obstacle seen anywhere outside the cone, even behind, makes the robot turn.
// Sends a 10-byte range-and-bearing message every tick (its index and the tick), as the benchmark asks.
//
// diffusion_wheels() is the pure law; bench/diffusion_driver.hpp applies the same function in-process.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"

namespace swarm::agent {

struct DiffusionParams {
  double alpha = 7.5;            // degrees: half-width of the go-straight cone
  double delta = 0.1;            // largest mean proximity vector length that still goes straight
  double velocity = 5.0;         // cm/s at the wheel rim (ARGoS' SetLinearVelocity unit)
  double wheel_radius = 0.032;   // m, to turn velocity into wheel angular speed (Table 3.1: 0.032)
};

DiffusionParams default_diffusion_params();
std::vector<ParamInfo> diffusion_param_infos();
DiffusionParams diffusion_params(const std::map<std::string, double>& values);

struct DiffusionWheels {
  double left = 0, right = 0;  // rad/s
};

// The law, from 24 proximity readings (value in [0,1], angle in the robot frame, rad).
DiffusionWheels diffusion_wheels(const DiffusionParams& params, const std::array<double, kProximitySensors>& value,
                                 const std::array<double, kProximitySensors>& angle);

// The 10-byte message: the robot's index and the tick, little-endian, then two marker bytes.
RabPayload diffusion_message(std::uint32_t robot_index, std::uint32_t tick);

class DiffusionController : public FootBotController {
 public:
  DiffusionController(const DiffusionParams& params, const ControllerContext& context);
  FootBotActions step(const FootBotReadings& readings) override;

 private:
  DiffusionParams params_;
  std::uint32_t index_;
};

std::unique_ptr<FootBotController> make_diffusion(const std::map<std::string, double>& values,
                                                  const ControllerContext& context);

}  // namespace swarm::agent
