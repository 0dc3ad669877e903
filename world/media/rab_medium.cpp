#include "world/media/rab_medium.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>

#include "world/sensors/positioning.hpp"

namespace swarm::world {
namespace {

double wrap_angle(double angle) {
  // Already in (-pi, pi] (atan2's range but for -pi): remainder would return it unchanged, bit for bit.
  if (angle > -M_PI && angle <= M_PI) return angle;
  angle = std::remainder(angle, 2 * M_PI);
  return angle <= -M_PI ? angle + 2 * M_PI : angle;
}

// Bearing noise is noise_std_dev / range rad (the range noise seen from the receiver as an angle); below
// this range the angle would blow up, so it is taken at this range.
constexpr double kMinBearingNoiseRange = 0.01;

}  // namespace

RabMedium::RabMedium(const RabMediumParams& params, std::uint64_t seed) : params_(params), rng_(seed) {}

void RabMedium::deliver(const std::vector<RabDevice>& devices, const ObstacleSet& obstacles,
                        std::vector<std::vector<RabPacketOut>>& inbox, const ParallelFor& parallel_for) {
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
  auto cell_of = [&](const Eigen::Vector3d& p) {
    // Truncation instead of floor: they differ only below 0, where the clamp makes both 0.
    const long cx = std::clamp(static_cast<long>((p.x() - lo.x()) / cell), 0L, width - 1);
    const long cy = std::clamp(static_cast<long>((p.y() - lo.y()) / cell), 0L, height - 1);
    return static_cast<std::size_t>(cy * width + cx);
  };
  receiver_order_.resize(count);
  std::iota(receiver_order_.begin(), receiver_order_.end(), 0);
  if (grid) {
    // A wide, sparse layout gets larger cells (still correct) so the grid stays O(N) in memory.
    const double max_cells = 4.0 * static_cast<double>(count) + 256;
    while ((std::floor((hi.x() - lo.x()) / cell) + 1) * (std::floor((hi.y() - lo.y()) / cell) + 1) > max_cells) {
      cell *= 2;
    }
    width = static_cast<long>(std::floor((hi.x() - lo.x()) / cell)) + 1;
    height = static_cast<long>(std::floor((hi.y() - lo.y()) / cell)) + 1;
    cell_start_.assign(static_cast<std::size_t>(width * height) + 1, 0);
    cell_emitters_.clear();
    std::size_t emitters = 0;
    for (const RabDevice& d : devices) {
      if (!d.emitting || !(d.range > 0)) continue;
      ++cell_start_[cell_of(d.position) + 1];
      ++emitters;
    }
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    cell_emitters_.resize(emitters);
    std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t j = 0; j < count; ++j) {
      const RabDevice& d = devices[j];
      if (!d.emitting || !(d.range > 0)) continue;
      // Filled in index order, so each cell's list is sorted by sender index.
      cell_emitters_[static_cast<std::size_t>(fill[cell_of(d.position)]++)] = {
          d.position, d.range, static_cast<std::int32_t>(j), d.owner, d.payload};
    }
    // Receivers in the order of their cells (index order within a cell), so that receivers handled one after
    // the other look at the same neighbourhood and find its devices and bodies in cache. Only the order of
    // the work changes: each receiver's packets are its own.
    // A counting sort, stable, like the emitters' grid above.
    receiver_cell_.resize(count);
    receiver_start_.assign(cell_start_.size(), 0);
    for (std::size_t i = 0; i < count; ++i) {
      const RabDevice& d = devices[i];
      receiver_cell_[i] = std::isfinite(d.position.x()) && std::isfinite(d.position.y()) ? cell_of(d.position) : 0;
      ++receiver_start_[receiver_cell_[i] + 1];
    }
    for (std::size_t c = 1; c < receiver_start_.size(); ++c) receiver_start_[c] += receiver_start_[c - 1];
    for (std::size_t i = 0; i < count; ++i) {
      receiver_order_[static_cast<std::size_t>(receiver_start_[receiver_cell_[i]]++)] = static_cast<std::int32_t>(i);
    }
  }

  auto run = [&](const std::function<void(std::size_t, std::size_t)>& body) {
    if (parallel_for) {
      parallel_for(count, body);
    } else {
      body(0, count);
    }
  };
  const bool draws = params_.packet_drop_prob > 0 || params_.noise_std_dev > 0;

  // Pass 1, geometry: for each receiver, the emitters that reach it unoccluded, in sender order, into its
  // inbox with their true range, bearings and payload. No random draws, so the receivers can go in any order
  // and on any thread. Without draws the nearest-first bound is applied here as well, and the inbox is final.
  std::atomic<std::uint64_t> in_range{0}, occluded{0}, truncated{0};
  run([&](std::size_t begin, std::size_t end) {
    // An emitter that reaches the receiver, pointing at the grid's copy of it (or at the device itself when
    // there is no grid), so that finishing its packet reads memory already in cache.
    struct Candidate {
      std::int32_t sender;
      double range;
      const Eigen::Vector3d* position;
      std::int32_t owner;
      const RabBytes* payload;
    };
    std::vector<Candidate> candidates;
    std::vector<Ranged> scratch;
    SegmentFan fan;
    std::size_t region_cell = std::numeric_limits<std::size_t>::max();
    std::uint64_t part_in_range = 0, part_occluded = 0, part_truncated = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const auto i = static_cast<std::size_t>(receiver_order_[k]);
      const RabDevice& receiver = devices[i];
      if (grid && params_.check_occlusions && receiver_cell_[i] != region_cell) {
        // The receivers come cell by cell: the bodies around a cell, as far as any emitter's range, are
        // taken from the obstacle grid once for all its receivers.
        region_cell = receiver_cell_[i];
        const Eigen::Vector2d cell_lo = lo + cell * Eigen::Vector2d(static_cast<double>(region_cell % width),
                                                                    static_cast<double>(region_cell / width));
        const Eigen::Vector2d around = Eigen::Vector2d::Constant(max_range + 0.01);
        fan.gather_region(obstacles, cell_lo - around, cell_lo + Eigen::Vector2d::Constant(cell) + around);
      }
      candidates.clear();
      auto consider = [&](std::int32_t j, const Eigen::Vector3d& position, double emitter_range,
                          std::int32_t owner, const RabBytes& payload) {
        if (static_cast<std::size_t>(j) == i) return;
        const double range_squared = (position - receiver.position).squaredNorm();
        // Far beyond the range (by more than any rounding): out, without the square root. Otherwise the
        // exact test below decides, on the same numbers as ever.
        if (range_squared > emitter_range * emitter_range * (1 + 1e-9)) return;
        const double range = std::sqrt(range_squared);  // = .norm()
        if (range > emitter_range) return;  // ARGoS: the emitter's range decides
        candidates.push_back({j, range, &position, owner, &payload});
      };
      if (grid) {
        const long cx = static_cast<long>(std::floor((receiver.position.x() - lo.x()) / cell));
        const long cy = static_cast<long>(std::floor((receiver.position.y() - lo.y()) / cell));
        for (long y = std::max(0L, cy - 1); y <= std::min(height - 1, cy + 1); ++y) {
          for (long x = std::max(0L, cx - 1); x <= std::min(width - 1, cx + 1); ++x) {
            const std::size_t c = static_cast<std::size_t>(y * width + x);
            for (std::int32_t e = cell_start_[c]; e < cell_start_[c + 1]; ++e) {
              const EmitterEntry& emitter = cell_emitters_[static_cast<std::size_t>(e)];
              consider(emitter.device, emitter.position, emitter.range, emitter.owner, emitter.payload);
            }
          }
        }
        // Senders in index order (the cells' lists are each sorted, not their union): the inbox order and
        // the order of pass 2's random draws depend on it. Only those in range are sorted.
        std::sort(candidates.begin(), candidates.end(),
                  [](const Candidate& a, const Candidate& b) { return a.sender < b.sender; });
      } else {
        for (std::size_t j = 0; j < count; ++j) {
          const RabDevice& d = devices[j];
          if (d.emitting && d.range > 0) consider(static_cast<std::int32_t>(j), d.position, d.range, d.owner, d.payload);
        }
      }
      if (params_.check_occlusions && !candidates.empty()) {
        // Every line of sight to this receiver is at most as long as the farthest candidate's range (padded:
        // range^2 rounds either way of the squared length the fan computes, and a longer segment than the
        // reach would go the slow way).
        double reach = 0;
        for (const Candidate& candidate : candidates) reach = std::max(reach, candidate.range);
        fan.gather(obstacles, receiver.position, receiver.owner, reach * (1 + 1e-9));
      }
      std::vector<RabPacketOut>& packets = inbox[i];
      const double cos_yaw = std::cos(receiver.yaw), sin_yaw = std::sin(receiver.yaw);
      for (const Candidate& candidate : candidates) {
        ++part_in_range;
        const Eigen::Vector3d& position = *candidate.position;
        // = obstacles.segment_blocked(emitter.position, receiver.position, emitter.owner, receiver.owner)
        if (params_.check_occlusions && fan.blocked(position, candidate.owner)) {
          ++part_occluded;
          continue;
        }
        const Eigen::Vector3d offset = position - receiver.position;
        RabPacketOut& packet = packets.emplace_back();
        packet.sender = candidate.sender;
        packet.range = candidate.range;
        // Rotate the offset into the receiver frame (by -yaw): bearing counter-clockwise from its heading.
        const double local_x = cos_yaw * offset.x() + sin_yaw * offset.y();
        const double local_y = -sin_yaw * offset.x() + cos_yaw * offset.y();
        packet.horizontal_bearing = wrap_angle(std::atan2(local_y, local_x));
        // Elevation atan2(dz, horizontal distance); for dz = +-0 (two devices at one height, every pair of
        // foot-bots) that is dz itself, without the hypot and the atan2.
        packet.vertical_bearing =
            offset.z() == 0 ? offset.z() : std::atan2(offset.z(), std::hypot(offset.x(), offset.y()));
        packet.payload = *candidate.payload;
      }
      if (!draws) part_truncated += keep_nearest(packets, nullptr, scratch);
    }
    in_range += part_in_range;
    occluded += part_occluded;
    truncated += part_truncated;
  });
  stats_.in_range += in_range;
  stats_.occluded += occluded;

  // Pass 2, only with random draws: drops and noise, receiver by receiver, then the nearest-first bound. The
  // draws come from one stream in receiver-index then sender order, so this pass runs in that order on this
  // thread.
  std::uint64_t dropped = 0, delivered = 0;
  if (draws) {
    std::vector<Ranged> scratch;
    std::vector<double> true_ranges;  // of the packets kept so far, for the nearest-first bound
    for (std::size_t i = 0; i < count; ++i) {
      std::vector<RabPacketOut>& packets = inbox[i];
      true_ranges.clear();
      // Completed in place: packets[kept] is written after packets[k >= kept] was read.
      std::size_t kept = 0;
      for (std::size_t k = 0; k < packets.size(); ++k) {
        if (params_.packet_drop_prob > 0 && portable_uniform(rng_) < params_.packet_drop_prob) {
          ++dropped;
          continue;
        }
        RabPacketOut packet = packets[k];  // true range and bearings, from pass 1
        const double range = packet.range;
        if (params_.noise_std_dev > 0) {
          const double bearing_std_dev = params_.noise_std_dev / std::max(range, kMinBearingNoiseRange);
          packet.range = std::max(0.0, range + params_.noise_std_dev * portable_normal(rng_));
          packet.horizontal_bearing = wrap_angle(packet.horizontal_bearing + bearing_std_dev * portable_normal(rng_));
          packet.vertical_bearing =
              std::clamp(packet.vertical_bearing + bearing_std_dev * portable_normal(rng_), -M_PI / 2, M_PI / 2);
        }
        packets[kept++] = packet;
        true_ranges.push_back(range);
      }
      packets.resize(kept);
      truncated += keep_nearest(packets, true_ranges.data(), scratch);
    }
  }
  for (const auto& packets : inbox) delivered += packets.size();
  stats_.dropped += dropped;
  stats_.delivered += delivered;
  stats_.truncated += truncated;
}

std::uint64_t RabMedium::keep_nearest(std::vector<RabPacketOut>& packets, const double* true_ranges,
                                      std::vector<Ranged>& scratch) const {
  const std::size_t bound = params_.max_packets_per_receiver;
  if (packets.size() <= bound) return 0;
  // Keep the nearest (true range, packets[k].range when true_ranges is null; ties by sender index), then
  // restore the sender order.
  scratch.clear();
  for (std::size_t k = 0; k < packets.size(); ++k) {
    scratch.push_back({packets[k], true_ranges ? true_ranges[k] : packets[k].range});
  }
  std::stable_sort(scratch.begin(), scratch.end(),
                   [](const Ranged& a, const Ranged& b) { return a.true_range < b.true_range; });
  const std::uint64_t truncated = scratch.size() - bound;
  scratch.resize(bound);
  std::sort(scratch.begin(), scratch.end(),
            [](const Ranged& a, const Ranged& b) { return a.packet.sender < b.packet.sender; });
  packets.clear();
  for (const Ranged& r : scratch) packets.push_back(r.packet);
  return truncated;
}

}  // namespace swarm::world
