#pragma once
// Range-and-bearing medium as ARGoS models it: every robot emits its payload each tick to every receiver
// within the emitter's range, unless the line of sight is occluded (robot bodies and boxes; switchable),
// with Gaussian noise on the range and a packet-drop probability. A uniform grid keyed by range keeps a tick
// O(N k) rather than O(N^2). Deterministic for a given seed and input order, with or without threads.
//
// A tick is one or two passes. Geometry (who reaches whom unoccluded, at which range and bearings, with which
// payload) draws no random numbers, so it goes receiver by receiver in grid-cell order (neighbours one after
// the other, in cache), on several threads if given, reading each emitter from the grid's own copy of it, with
// the occlusion tests of one receiver's lines of sight batched by a SegmentFan (world/sensors/obstacles.hpp).
// Without noise and drops that is all (the nearest-first bound is applied there too). With them, a second pass
// draws drops and noise in receiver-index and sender order, as the one random stream requires, then bounds.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "world/sensors/obstacles.hpp"

namespace swarm::world {

constexpr std::size_t kRabPayloadBytes = 10;
using RabBytes = std::array<std::uint8_t, kRabPayloadBytes>;

struct RabMediumParams {
  bool check_occlusions = true;
  double noise_std_dev = 0.0;     // m, range noise; bearings get noise_std_dev / range rad
  double packet_drop_prob = 0.0;  // [0, 1]
  std::size_t max_packets_per_receiver = 64;  // the wire bound; the nearest ones are kept
  double grid_cell_size = 0;      // m; 0 = the largest emitter range (never smaller than it)
  bool use_grid = true;           // false: test every pair (the reference the grid is tested against)
};

struct RabDevice {
  Eigen::Vector3d position{0, 0, 0};  // the emitter/receiver, world frame
  double yaw = 0;                     // receiver heading, for bearings in its frame
  double range = 3.0;                 // emitter range, m
  std::int32_t owner = -1;            // the robot's index in the ObstacleSet (its own body never occludes)
  bool emitting = true;
  RabBytes payload{};
};

struct RabPacketOut {
  std::int32_t sender = -1;           // device index (for tests and logs; receivers on the wire get no id)
  double range = 0;
  double horizontal_bearing = 0;      // rad, receiver frame, counter-clockwise from its heading
  double vertical_bearing = 0;        // rad, elevation
  RabBytes payload{};
};

struct RabStats {
  std::uint64_t in_range = 0;
  std::uint64_t occluded = 0;
  std::uint64_t dropped = 0;
  std::uint64_t delivered = 0;
  std::uint64_t truncated = 0;    // received but over max_packets_per_receiver (the farthest ones)
};

// Runs body(begin, end) over sub-ranges that together cover [0, count) exactly once, possibly several at once on
// other threads, and returns when all are done. The medium only hands it work whose result does not depend on
// how the range is split or in which order the parts run, so any split gives the same inboxes.
using ParallelFor =
    std::function<void(std::size_t count, const std::function<void(std::size_t begin, std::size_t end)>& body)>;

class RabMedium {
 public:
  RabMedium(const RabMediumParams& params, std::uint64_t seed);

  // inbox[i] receives the packets for device i, ordered by sender index. inbox is resized to devices.size().
  // parallel_for, when given, runs the per-receiver work (see ParallelFor); the inboxes and stats are the same
  // with or without it, bit for bit.
  void deliver(const std::vector<RabDevice>& devices, const ObstacleSet& obstacles,
               std::vector<std::vector<RabPacketOut>>& inbox, const ParallelFor& parallel_for = nullptr);

  const RabStats& stats() const { return stats_; }

 private:
  RabMediumParams params_;
  std::mt19937_64 rng_;
  RabStats stats_;
  // The emitters' grid (CSR), reused. An entry copies what the range test needs, so that the receivers
  // scanning a cell read it in sequence instead of the devices at random.
  struct EmitterEntry {
    Eigen::Vector3d position;
    double range;
    std::int32_t device;
    std::int32_t owner;
    RabBytes payload;
  };
  // A packet with the true range it is ranked by for max_packets_per_receiver.
  struct Ranged {
    RabPacketOut packet;
    double true_range;
  };
  // Keeps the max_packets_per_receiver nearest packets, in sender order; returns how many it dropped.
  std::uint64_t keep_nearest(std::vector<RabPacketOut>& packets, const double* true_ranges,
                             std::vector<Ranged>& scratch) const;

  std::vector<std::int32_t> cell_start_;
  std::vector<EmitterEntry> cell_emitters_;
  std::vector<std::int32_t> receiver_order_;           // receivers grouped by grid cell, reused
  std::vector<std::size_t> receiver_cell_;
  std::vector<std::int32_t> receiver_start_;
};

}  // namespace swarm::world
