#include "world/media/rab_medium.hpp"

#include <algorithm>
#include <cmath>

#include "world/sensors/positioning.hpp"

namespace swarm::world {
namespace {

double wrap_angle(double angle) {
  angle = std::remainder(angle, 2 * M_PI);
  return angle <= -M_PI ? angle + 2 * M_PI : angle;
}

// Bearing noise is noise_std_dev / range rad (the range noise seen from the receiver as an angle); below
// this range the angle would blow up, so it is taken at this range.
constexpr double kMinBearingNoiseRange = 0.01;

}  // namespace

RabMedium::RabMedium(const RabMediumParams& params, std::uint64_t seed) : params_(params), rng_(seed) {}

void RabMedium::deliver(const std::vector<RabDevice>& devices, const ObstacleSet& obstacles,
                        std::vector<std::vector<RabPacketOut>>& inbox) {
  const std::size_t count = devices.size();
  inbox.resize(count);
  for (auto& packets : inbox) packets.clear();
  if (count == 0) return;

  // Uniform grid over the emitters. With cell size >= the largest emitter range, every emitter that reaches
  // a receiver (horizontal distance <= 3D distance <= range) lies in the receiver's cell or one of its 8
  // neighbours, so a receiver looks at 3x3 cells: O(N k).
  double max_range = 0;
  bool any_emitter = false;
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  for (const RabDevice& d : devices) {
    if (!d.emitting || !(d.range > 0)) continue;
    max_range = std::max(max_range, d.range);
    if (!any_emitter) {
      lo = hi = d.position.head<2>();
      any_emitter = true;
    } else {
      lo = lo.cwiseMin(d.position.head<2>());
      hi = hi.cwiseMax(d.position.head<2>());
    }
  }
  if (!any_emitter) return;
  const bool grid = params_.use_grid && std::isfinite(max_range) && std::isfinite(lo.x()) &&
                    std::isfinite(lo.y()) && std::isfinite(hi.x()) && std::isfinite(hi.y());
  double cell = std::max(params_.grid_cell_size, max_range);
  long width = 1, height = 1;
  if (grid) {
    // A wide, sparse layout gets larger cells (still correct) so the grid stays O(N) in memory.
    const double max_cells = 4.0 * static_cast<double>(count) + 256;
    while ((std::floor((hi.x() - lo.x()) / cell) + 1) * (std::floor((hi.y() - lo.y()) / cell) + 1) > max_cells) {
      cell *= 2;
    }
    width = static_cast<long>(std::floor((hi.x() - lo.x()) / cell)) + 1;
    height = static_cast<long>(std::floor((hi.y() - lo.y()) / cell)) + 1;
    cell_start_.assign(static_cast<std::size_t>(width * height) + 1, 0);
    cell_items_.clear();
    auto cell_of = [&](const Eigen::Vector3d& p) {
      const long cx = std::clamp(static_cast<long>(std::floor((p.x() - lo.x()) / cell)), 0L, width - 1);
      const long cy = std::clamp(static_cast<long>(std::floor((p.y() - lo.y()) / cell)), 0L, height - 1);
      return static_cast<std::size_t>(cy * width + cx);
    };
    std::size_t emitters = 0;
    for (const RabDevice& d : devices) {
      if (!d.emitting || !(d.range > 0)) continue;
      ++cell_start_[cell_of(d.position) + 1];
      ++emitters;
    }
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    cell_items_.resize(emitters);
    std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t j = 0; j < count; ++j) {
      const RabDevice& d = devices[j];
      if (!d.emitting || !(d.range > 0)) continue;
      // Filled in index order, so each cell's list is sorted by sender index.
      cell_items_[static_cast<std::size_t>(fill[cell_of(d.position)]++)] = static_cast<std::int32_t>(j);
    }
  }

  std::vector<std::int32_t> candidates;
  struct Received {
    RabPacketOut packet;
    double true_range;
  };
  std::vector<Received> received;
  for (std::size_t i = 0; i < count; ++i) {
    const RabDevice& receiver = devices[i];
    candidates.clear();
    if (grid) {
      const long cx = static_cast<long>(std::floor((receiver.position.x() - lo.x()) / cell));
      const long cy = static_cast<long>(std::floor((receiver.position.y() - lo.y()) / cell));
      for (long y = std::max(0L, cy - 1); y <= std::min(height - 1, cy + 1); ++y) {
        for (long x = std::max(0L, cx - 1); x <= std::min(width - 1, cx + 1); ++x) {
          const std::size_t c = static_cast<std::size_t>(y * width + x);
          candidates.insert(candidates.end(), cell_items_.begin() + cell_start_[c],
                            cell_items_.begin() + cell_start_[c + 1]);
        }
      }
      std::sort(candidates.begin(), candidates.end());  // senders in index order: the rng stream depends on it
    } else {
      for (std::size_t j = 0; j < count; ++j) {
        if (devices[j].emitting && devices[j].range > 0) candidates.push_back(static_cast<std::int32_t>(j));
      }
    }

    received.clear();
    const double cos_yaw = std::cos(receiver.yaw), sin_yaw = std::sin(receiver.yaw);
    for (const std::int32_t j : candidates) {
      if (static_cast<std::size_t>(j) == i) continue;
      const RabDevice& emitter = devices[static_cast<std::size_t>(j)];
      const Eigen::Vector3d offset = emitter.position - receiver.position;
      const double range = offset.norm();
      if (range > emitter.range) continue;  // ARGoS: the emitter's range decides
      ++stats_.in_range;
      if (params_.check_occlusions &&
          obstacles.segment_blocked(emitter.position, receiver.position, emitter.owner, receiver.owner)) {
        ++stats_.occluded;
        continue;
      }
      if (params_.packet_drop_prob > 0 && portable_uniform(rng_) < params_.packet_drop_prob) {
        ++stats_.dropped;
        continue;
      }
      // Rotate the offset into the receiver frame (by -yaw): bearing counter-clockwise from its heading.
      const double local_x = cos_yaw * offset.x() + sin_yaw * offset.y();
      const double local_y = -sin_yaw * offset.x() + cos_yaw * offset.y();
      const double horizontal_distance = std::hypot(offset.x(), offset.y());
      Received r;
      r.true_range = range;
      r.packet.sender = j;
      r.packet.range = range;
      r.packet.horizontal_bearing = wrap_angle(std::atan2(local_y, local_x));
      r.packet.vertical_bearing = std::atan2(offset.z(), horizontal_distance);
      r.packet.payload = emitter.payload;
      if (params_.noise_std_dev > 0) {
        const double bearing_std_dev = params_.noise_std_dev / std::max(range, kMinBearingNoiseRange);
        r.packet.range = std::max(0.0, range + params_.noise_std_dev * portable_normal(rng_));
        r.packet.horizontal_bearing =
            wrap_angle(r.packet.horizontal_bearing + bearing_std_dev * portable_normal(rng_));
        r.packet.vertical_bearing = std::clamp(r.packet.vertical_bearing + bearing_std_dev * portable_normal(rng_),
                                               -M_PI / 2, M_PI / 2);
      }
      received.push_back(r);
    }

    if (received.size() > params_.max_packets_per_receiver) {
      // Keep the nearest (true range; ties by sender index), then restore the sender order.
      std::stable_sort(received.begin(), received.end(),
                       [](const Received& a, const Received& b) { return a.true_range < b.true_range; });
      stats_.truncated += received.size() - params_.max_packets_per_receiver;
      received.resize(params_.max_packets_per_receiver);
      std::sort(received.begin(), received.end(),
                [](const Received& a, const Received& b) { return a.packet.sender < b.packet.sender; });
    }
    stats_.delivered += received.size();
    inbox[i].reserve(received.size());
    for (const Received& r : received) inbox[i].push_back(r.packet);
  }
}

}  // namespace swarm::world
