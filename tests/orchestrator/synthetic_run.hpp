#pragma once
// A hand-made run of the thesis scenario (experiments/thesis.argos: line group "sdl", circle group "ebc"),
// 20 s at 10 ticks per second, whose convergence is known in closed form:
//   foot-bots fb0..fb3 at x = (i - 1.5) s(t), y = +a, -a, -a, +a, with s = 1 + 0.5 e^(-t/2), a = 0.3 e^(-t/2):
//     spacing error 0.5 e^(-t/2) < 0.1 from t > 2 ln 5 = 3.22 s (first sample 3.3 s, where it is 0.0960);
//     RMS distance to the line a < 0.05 from t > 2 ln 6 = 3.58 s (first sample 3.6 s): converged at 3.6 s;
//   eye-bots eb0..eb3 evenly spaced, orbiting at 0.2 rad/s, radius 1.5 - e^(-t), altitude min(3, 1.1 t):
//     radius error e^(-t) / 1.5 < 0.05 from 2.59 s, altitude error < 0.1 from 2.64 s: converged at 2.7 s.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

namespace swarm::testing {

inline constexpr double kSyntheticLineConvergence = 3.6;
inline constexpr double kSyntheticLineBandEntry = 3.3;
inline constexpr double kSyntheticCircleConvergence = 2.7;

inline void write_synthetic_poses(const std::string& path) {
  std::ofstream out(path);
  out << "time,tick,robot,kind,x,y,z,yaw,alive\n";
  char row[160];
  for (int k = 0; k <= 200; ++k) {
    const double t = k / 10.0;
    const double s = 1 + 0.5 * std::exp(-t / 2), a = 0.3 * std::exp(-t / 2);
    for (int i = 0; i < 4; ++i) {
      const double y = (i == 0 || i == 3) ? a : -a;
      std::snprintf(row, sizeof(row), "%.3f,%d,fb%d,foot-bot,%.6f,%.6f,0.000000,%.6f,1\n", t, k, i, (i - 1.5) * s, y,
                    0.1 * i + 0.05 * t);
      out << row;
    }
    const double radius = 1.5 - std::exp(-t), z = std::min(3.0, 1.1 * t);
    for (int i = 0; i < 4; ++i) {
      const double angle = M_PI / 2 * i + 0.2 * t;
      std::snprintf(row, sizeof(row), "%.3f,%d,eb%d,eye-bot,%.6f,%.6f,%.6f,%.6f,1\n", t, k, i,
                    radius * std::cos(angle), radius * std::sin(angle), z, angle + M_PI / 2);
      out << row;
    }
  }
}

}  // namespace swarm::testing
