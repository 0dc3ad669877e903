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

// Random draws every noisy model uses, built from raw mt19937_64 output so a seed gives the same numbers
// with every standard library (the std:: distributions' algorithms are implementation-defined).
double portable_uniform(std::mt19937_64& rng);  // [0, 1), one draw
double portable_normal(std::mt19937_64& rng);   // standard normal, two draws (Box-Muller)

// Adds N(0, position_noise_std_dev) to x, y and z and N(0, yaw_noise_std_dev) to the yaw (wrapped to
// (-pi, pi]); draws nothing for a zero standard deviation, so a noiseless reading is exact.
PositioningReading sense_positioning(const PositioningParams& params, const Eigen::Vector3d& position,
                                     double yaw, std::mt19937_64& rng);

}  // namespace swarm::world
