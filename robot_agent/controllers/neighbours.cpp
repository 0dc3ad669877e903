#include "robot_agent/controllers/neighbours.hpp"

#include <cmath>

namespace swarm::agent {

namespace {
// A gap between readings longer than this many tick periods makes the remembered neighbours stale.
constexpr double kMaxStepsBetweenReadings = 10;
}  // namespace

StepClock::Step StepClock::advance(double time) {
  Step step;
  step.dt = tick_period_;
  if (has_previous_) {
    const double elapsed = time - previous_time_;
    if (elapsed > kMaxStepsBetweenReadings * tick_period_) {
      step.stale = true;
    } else if (elapsed > 0) {
      step.dt = elapsed;
    }
    now_ += step.dt;
  }
  previous_time_ = time;
  has_previous_ = true;
  step.now = now_;
  return step;
}

const std::vector<Neighbour>& NeighbourTable::update(const std::vector<RabReading>& packets, const Pose2& pose,
                                                     const StepClock::Step& step) {
  if (step.stale) tracks_.clear();
  const Eigen::Vector2d own(pose.x, pose.y);

  // This step's foot-bots, by index, the nearer packet if an index is heard twice.
  std::map<int, Neighbour> heard;
  for (const RabReading& packet : packets) {
    const auto sender = rab::decode(packet.data);
    if (!sender || sender->kind != rab::kFootBot || sender->index == own_index_) continue;
    Neighbour neighbour;
    neighbour.index = sender->index;
    neighbour.distance = packet.range * std::cos(packet.vertical_bearing);
    neighbour.direction = pose.yaw + packet.horizontal_bearing;
    neighbour.position =
        own + neighbour.distance * Eigen::Vector2d(std::cos(neighbour.direction), std::sin(neighbour.direction));
    neighbour.fresh = true;
    neighbour.motion = rab::decode_motion(packet.data);
    const auto [it, inserted] = heard.emplace(sender->index, neighbour);
    if (!inserted && neighbour.distance < it->second.distance) it->second = neighbour;
  }

  // d/dt(d_ij): the change of the measured distance since the foot-bot was last heard, low-passed.
  const double smoothing = params_.rate_filter > 0 ? step.dt / (params_.rate_filter + step.dt) : 1.0;
  for (auto& [index, neighbour] : heard) {
    const auto found = tracks_.find(index);
    const bool known = found != tracks_.end();
    Track& track = tracks_[index];
    const double since = step.now - track.heard_at;
    if (known && since > 0) {
      const double raw_rate = (neighbour.distance - track.distance) / since;
      track.rate = track.has_rate ? track.rate + smoothing * (raw_rate - track.rate) : raw_rate;
      track.has_rate = true;
    }
    track.position = neighbour.position;
    track.distance = neighbour.distance;
    track.heard_at = step.now;
    track.motion = neighbour.motion;
    neighbour.rate = track.has_rate ? track.rate : 0.0;
  }

  // Forget foot-bots not heard for longer than the timeout; until then one whose packets are lost stays where it
  // was last heard (or moves on with the velocity it told), with no relative speed.
  known_.clear();
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    const Track& track = it->second;
    const double age = step.now - track.heard_at;
    if (age > params_.timeout + 1e-9) {
      it = tracks_.erase(it);
      continue;
    }
    const auto fresh = heard.find(it->first);
    if (fresh != heard.end()) {
      known_.push_back(fresh->second);
    } else {
      Neighbour remembered;
      remembered.index = it->first;
      remembered.position = track.position;
      if (params_.extrapolate && track.motion) {
        remembered.position += age * Eigen::Vector2d(track.motion->vx, track.motion->vy);
      }
      const Eigen::Vector2d offset = remembered.position - own;
      remembered.distance = offset.norm();
      remembered.direction = std::atan2(offset.y(), offset.x());
      remembered.motion = track.motion;
      known_.push_back(remembered);
    }
    ++it;
  }
  return known_;
}

Eigen::Vector2d proximity_repulsion(const FootBotReadings& readings, double gain) {
  Eigen::Vector2d force(0, 0);
  if (gain == 0) return force;
  for (const ProximityReading& proximity : readings.proximity) {
    const double angle = readings.pose.yaw + proximity.angle;
    force -= gain * proximity.value * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  return force;
}

double wrap_angle(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }

}  // namespace swarm::agent
