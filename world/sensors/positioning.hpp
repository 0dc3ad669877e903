#pragma once
// Positioning sensor (ARGoS "positioning"): the robot's pose, with optional Gaussian noise.
#include <Eigen/Core>

#include <random>

namespace swarm::world {

struct PositioningParams {
  double position_noise_std_dev = 0.0;  // m
  double yaw_noise_std_dev = 0.0;       // rad
};

struct PositioningReading {
  Eigen::Vector3d position{0, 0, 0};
  double yaw = 0;
};

PositioningReading sense_positioning(const PositioningParams& params, const Eigen::Vector3d& position,
                                     double yaw, std::mt19937_64& rng);

}  // namespace swarm::world
