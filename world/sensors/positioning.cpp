#include "world/sensors/positioning.hpp"

#include <cmath>

namespace swarm::world {

double portable_uniform(std::mt19937_64& rng) {
  // The top 53 bits of one draw: exactly representable, in [0, 1), the same on every standard library
  // (std::uniform_real_distribution's algorithm is implementation-defined; mt19937_64's output is not).
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

double portable_normal(std::mt19937_64& rng) {
  // Box-Muller from two uniforms, one value per call so the number of draws per sample is fixed (2).
  const double u1 = 1.0 - portable_uniform(rng);  // (0, 1]: log is finite
  const double u2 = portable_uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

PositioningReading sense_positioning(const PositioningParams& params, const Eigen::Vector3d& position,
                                     double yaw, std::mt19937_64& rng) {
  PositioningReading reading;
  reading.position = position;
  reading.yaw = yaw;
  if (params.position_noise_std_dev > 0) {
    for (int axis = 0; axis < 3; ++axis) reading.position[axis] += params.position_noise_std_dev * portable_normal(rng);
  }
  if (params.yaw_noise_std_dev > 0) {
    reading.yaw = std::remainder(yaw + params.yaw_noise_std_dev * portable_normal(rng), 2 * M_PI);
    if (reading.yaw <= -M_PI) reading.yaw += 2 * M_PI;
  }
  return reading;
}

}  // namespace swarm::world
