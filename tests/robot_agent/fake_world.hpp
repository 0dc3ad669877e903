#pragma once
// A tiny fake world for closed-loop tests of foot-bot controllers, without the world server, DDS or processes.
// Kept simple on purpose:
//   - foot-bots are unicycles integrating eq. (5) exactly over the tick from the commanded wheel speeds
//     (instantaneous wheels, clamped to +-10 rad/s), wheel 1 = right_wheel_speed as the interface and the world's
//     drive model define it; overlapping bodies (radius 0.085 m) are pushed apart, as a contact solver would;
//   - tick 0.1 s; commands computed from tick k's readings move the robots from tick k to k+1;
//   - readings are exact: the pose; a range-and-bearing packet from every robot within 3 m (range and bearing
//     from the poses, payload from that sender's previous actions), optionally not when another body cuts the
//     line of sight (occlusion, as the world's medium does by default); 24 proximity sensors that read 0 unless
//     another body's surface is within 0.1 m of this one's, then the sensor facing it reads 1 - gap / 0.1 and
//     its two neighbours half that.
// Range-and-bearing noise and packet loss can be switched on (Impairments).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"

namespace swarm::agent::fake {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTick = 0.1;
constexpr double kRabRange = 3.0;
constexpr double kBodyRadius = 0.085;
constexpr double kProximityRange = 0.1;
constexpr double kMaxWheelSpeed = 10.0;
constexpr double kHalfAxle = 0.058;
constexpr double kWheelRadius = 0.032;

inline double wrap(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }

// Uniform in [0, 1) from the raw 64-bit output, which the standard fixes (the distributions it does not).
inline double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// `count` poses uniformly in the square [-half_size, half_size]^2 around (cx, cy) with random headings, no two
// centres closer than min_separation.
inline std::vector<Pose2> random_starts(std::uint64_t seed, int count, double half_size = 2.5,
                                        double min_separation = 0.3, double cx = 0, double cy = 0) {
  std::mt19937_64 rng(seed);
  std::vector<Pose2> poses;
  while (static_cast<int>(poses.size()) < count) {
    Pose2 pose{cx - half_size + 2 * half_size * uniform(rng), cy - half_size + 2 * half_size * uniform(rng),
               -kPi + 2 * kPi * uniform(rng)};
    bool clear = true;
    for (const Pose2& other : poses) {
      clear = clear && std::hypot(pose.x - other.x, pose.y - other.y) >= min_separation;
    }
    if (clear) poses.push_back(pose);
  }
  return poses;
}

// Whether every robot can reach every other through hops of at most `range`.
inline bool connected(const std::vector<Pose2>& poses, double range) {
  if (poses.empty()) return true;
  std::vector<bool> reached(poses.size(), false);
  std::vector<std::size_t> frontier{0};
  reached[0] = true;
  while (!frontier.empty()) {
    const std::size_t at = frontier.back();
    frontier.pop_back();
    for (std::size_t other = 0; other < poses.size(); ++other) {
      if (!reached[other] && std::hypot(poses[other].x - poses[at].x, poses[other].y - poses[at].y) <= range) {
        reached[other] = true;
        frontier.push_back(other);
      }
    }
  }
  return std::all_of(reached.begin(), reached.end(), [](bool r) { return r; });
}

// Range-and-bearing impairments, off by default.
struct Impairments {
  double range_noise = 0;  // m, standard deviation; bearings get range_noise / range rad
  double drop = 0;         // packet drop probability
  std::uint64_t seed = 0;
};

struct WorldOptions {
  Impairments impairments;
  // Bodies with no controller (a switched-off robot): they block, show on proximity, do not emit.
  std::vector<Pose2> parked;
  bool occlusions = false;  // a body whose disc cuts the segment between two robots blocks their packets
  double rab_range = kRabRange;
};

// Makes robot i's controller; the id is "fb<i>".
using ControllerFactory = std::function<std::unique_ptr<FootBotController>(const ControllerContext&)>;

class FakeFootBotWorld {
 public:
  FakeFootBotWorld(const std::vector<Pose2>& starts, const ControllerFactory& make, const WorldOptions& options = {})
      : poses_(starts), options_(options), rng_(options.impairments.seed) {
    for (std::size_t i = 0; i < starts.size(); ++i) {
      ControllerContext context;
      context.robot_id = "fb" + std::to_string(i);
      context.tick_period = kTick;
      context.seed = i;
      controllers_.push_back(make(context));
      alive_.push_back(true);
      last_actions_.emplace_back();
    }
  }

  void tick() {
    std::vector<FootBotActions> actions(poses_.size());
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      if (alive_[i]) actions[i] = controllers_[i]->step(readings_for(i));
    }
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      if (alive_[i]) move(poses_[i], actions[i]);
    }
    separate();
    last_actions_ = actions;
    ++tick_;
  }

  void run_for(double seconds) {
    const int ticks = static_cast<int>(std::lround(seconds / kTick));
    for (int k = 0; k < ticks; ++k) tick();
  }

  void kill(std::size_t robot) { alive_[robot] = false; }
  bool alive(std::size_t robot) const { return alive_[robot]; }
  // Smallest distance between two body centres so far (moving or parked), m.
  double closest_approach() const { return closest_; }
  double time() const { return tick_ * kTick; }
  const std::vector<Pose2>& poses() const { return poses_; }
  std::vector<Pose2> alive_poses() const {
    std::vector<Pose2> out;
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      if (alive_[i]) out.push_back(poses_[i]);
    }
    return out;
  }
  FootBotController& controller(std::size_t robot) { return *controllers_[robot]; }
  const FootBotActions& last_actions(std::size_t robot) const { return last_actions_[robot]; }
  // Mean |commanded body speed| over the alive robots at the last tick, m/s, from the wheel speeds (eq. 5).
  double mean_commanded_speed() const {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      if (!alive_[i]) continue;
      const double left = std::clamp(last_actions_[i].left_wheel_speed, -kMaxWheelSpeed, kMaxWheelSpeed);
      const double right = std::clamp(last_actions_[i].right_wheel_speed, -kMaxWheelSpeed, kMaxWheelSpeed);
      sum += std::abs(kWheelRadius / 2 * (left + right));
      ++n;
    }
    return n > 0 ? sum / n : 0.0;
  }

 private:
  double gaussian() {
    // Box-Muller on the raw generator output, so the sequence does not depend on the standard library.
    const double u1 = std::max(uniform(rng_), 1e-300);
    const double u2 = uniform(rng_);
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
  }

  // Whether a body other than a and b cuts the segment between their centres.
  bool occluded(std::size_t a, std::size_t b) const {
    const auto cuts = [&](const Pose2& body) {
      const double ex = poses_[b].x - poses_[a].x, ey = poses_[b].y - poses_[a].y;
      const double length2 = ex * ex + ey * ey;
      if (length2 <= 0) return false;
      const double t = std::clamp(((body.x - poses_[a].x) * ex + (body.y - poses_[a].y) * ey) / length2, 0.0, 1.0);
      return std::hypot(poses_[a].x + t * ex - body.x, poses_[a].y + t * ey - body.y) < kBodyRadius;
    };
    for (std::size_t k = 0; k < poses_.size(); ++k) {
      if (k != a && k != b && alive_[k] && cuts(poses_[k])) return true;
    }
    for (const Pose2& body : options_.parked) {
      if (cuts(body)) return true;
    }
    return false;
  }

  FootBotReadings readings_for(std::size_t self) {
    const Impairments& impairments = options_.impairments;
    FootBotReadings readings;
    readings.tick = tick_;
    readings.time = time();
    readings.pose = poses_[self];
    for (std::size_t s = 0; s < kProximitySensors; ++s) {
      readings.proximity[s].angle = wrap((7.5 + 15.0 * s) * kPi / 180);
    }
    for (const Pose2& body : options_.parked) sense_body(readings, body);
    for (std::size_t other = 0; other < poses_.size(); ++other) {
      if (other == self || !alive_[other]) continue;
      const double dx = poses_[other].x - poses_[self].x;
      const double dy = poses_[other].y - poses_[self].y;
      const double distance = std::hypot(dx, dy);
      const double bearing = wrap(std::atan2(dy, dx) - poses_[self].yaw);
      if (distance <= options_.rab_range && !(impairments.drop > 0 && uniform(rng_) < impairments.drop) &&
          !(options_.occlusions && occluded(self, other))) {
        RabReading packet;
        packet.range = distance;
        packet.horizontal_bearing = bearing;
        if (impairments.range_noise > 0) {
          packet.range = std::max(0.0, distance + impairments.range_noise * gaussian());
          packet.horizontal_bearing = wrap(bearing + impairments.range_noise / std::max(distance, 0.1) * gaussian());
        }
        packet.data = last_actions_[other].rab_data;
        readings.rab.push_back(packet);
      }
      sense_body(readings, poses_[other]);
    }
    return readings;
  }

  // Proximity: the sensor facing a body whose surface is within range reads 1 - gap / range, its two
  // neighbours half that.
  static void sense_body(FootBotReadings& readings, const Pose2& body) {
    const double dx = body.x - readings.pose.x;
    const double dy = body.y - readings.pose.y;
    const double gap = std::hypot(dx, dy) - 2 * kBodyRadius;
    if (gap >= kProximityRange) return;
    const double value = std::clamp(1 - gap / kProximityRange, 0.0, 1.0);
    const double bearing = wrap(std::atan2(dy, dx) - readings.pose.yaw);
    const int nearest = static_cast<int>(std::lround((bearing * 180 / kPi - 7.5) / 15.0));
    for (int offset = -1; offset <= 1; ++offset) {
      const int s = ((nearest + offset) % 24 + 24) % 24;
      const double v = offset == 0 ? value : value / 2;
      readings.proximity[s].value = std::max(readings.proximity[s].value, v);
    }
  }

  static void move(Pose2& pose, const FootBotActions& action) {
    const double left = std::clamp(action.left_wheel_speed, -kMaxWheelSpeed, kMaxWheelSpeed);
    const double right = std::clamp(action.right_wheel_speed, -kMaxWheelSpeed, kMaxWheelSpeed);
    // eq. (5), wheel 1 = right.
    const double v = kWheelRadius / 2 * (left + right);
    const double omega = kWheelRadius / (2 * kHalfAxle) * (right - left);
    if (std::abs(omega) < 1e-9) {
      pose.x += v * kTick * std::cos(pose.yaw);
      pose.y += v * kTick * std::sin(pose.yaw);
    } else {
      const double yaw_next = pose.yaw + omega * kTick;
      pose.x += v / omega * (std::sin(yaw_next) - std::sin(pose.yaw));
      pose.y -= v / omega * (std::cos(yaw_next) - std::cos(pose.yaw));
      pose.yaw = wrap(yaw_next);
    }
  }

  void separate() {
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      if (!alive_[i]) continue;
      for (const Pose2& body : options_.parked) {
        // A parked body does not move: push the robot out of it.
        const double dx = poses_[i].x - body.x;
        const double dy = poses_[i].y - body.y;
        const double distance = std::hypot(dx, dy);
        closest_ = std::min(closest_, distance);
        const double overlap = 2 * kBodyRadius - distance;
        if (overlap <= 0 || distance < 1e-12) continue;
        poses_[i].x += dx / distance * overlap;
        poses_[i].y += dy / distance * overlap;
      }
      for (std::size_t j = i + 1; j < poses_.size(); ++j) {
        if (!alive_[i] || !alive_[j]) continue;
        const double dx = poses_[j].x - poses_[i].x;
        const double dy = poses_[j].y - poses_[i].y;
        const double distance = std::hypot(dx, dy);
        closest_ = std::min(closest_, distance);
        const double overlap = 2 * kBodyRadius - distance;
        if (overlap <= 0 || distance < 1e-12) continue;
        poses_[i].x -= dx / distance * overlap / 2;
        poses_[i].y -= dy / distance * overlap / 2;
        poses_[j].x += dx / distance * overlap / 2;
        poses_[j].y += dy / distance * overlap / 2;
      }
    }
  }

  std::vector<Pose2> poses_;
  WorldOptions options_;
  std::mt19937_64 rng_;
  std::vector<std::unique_ptr<FootBotController>> controllers_;
  std::vector<bool> alive_;
  std::vector<FootBotActions> last_actions_;
  std::uint32_t tick_ = 0;
  double closest_ = std::numeric_limits<double>::infinity();
};

// Metrics over positions, shared by the behaviour tests.

// Every pair closer than `range`, as (i, j) with i < j.
inline std::vector<std::pair<std::size_t, std::size_t>> pairs_within(const std::vector<Pose2>& poses, double range) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    for (std::size_t j = i + 1; j < poses.size(); ++j) {
      if (std::hypot(poses[i].x - poses[j].x, poses[i].y - poses[j].y) <= range) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

inline double min_pairwise_distance(const std::vector<Pose2>& poses) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    for (std::size_t j = i + 1; j < poses.size(); ++j) {
      best = std::min(best, std::hypot(poses[i].x - poses[j].x, poses[i].y - poses[j].y));
    }
  }
  return best;
}

// |mean of the unit heading vectors|: 1 when all point the same way, ~0 for random headings.
inline double heading_order(const std::vector<Pose2>& poses) {
  double x = 0, y = 0;
  for (const Pose2& p : poses) {
    x += std::cos(p.yaw);
    y += std::sin(p.yaw);
  }
  return poses.empty() ? 0.0 : std::hypot(x, y) / static_cast<double>(poses.size());
}

}  // namespace swarm::agent::fake
