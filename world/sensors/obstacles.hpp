#pragma once
// The world as the sensors see it: vertical prisms (robot bodies as circles, boxes as oriented rectangles),
// each with a height, indexed by a uniform grid so a query touches only nearby shapes. Rebuilt from the
// state every tick; sensors get it by const reference.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace swarm::world {

struct CircleShape {
  Eigen::Vector2d center{0, 0};
  double radius = 0;
  double z_min = 0, z_max = 0;   // vertical extent, m
  std::int32_t owner = -1;       // robot index, or -1 (a cylinder of the arena)
};

struct BoxShape {
  Eigen::Vector2d center{0, 0};
  Eigen::Vector2d half_extents{0.5, 0.5};
  double yaw = 0;
  double z_min = 0, z_max = 0;
};

struct RayHit {
  bool hit = false;
  double distance = std::numeric_limits<double>::infinity();  // along the ray from its origin
  std::int32_t owner = -1;                                    // robot index for robots, -1 for boxes and cylinders
};

class ObstacleSet;

// The shapes around one point, gathered from the grid once for many short queries from there (the 24 rays
// of a proximity ring): a ray that stays within `reach` of the point can only hit these. Its raycast_2d
// gives the same nearest distance as ObstacleSet::raycast_2d for every such ray, without a grid traversal
// per ray; empty() says that no such ray can hit anything, so the caller can skip the rays altogether.
// Holds pointers into the set: valid until the set changes.
class NearbyObstacles {
 public:
  bool empty() const { return !overflow_ && circle_count_ == 0 && box_count_ == 0; }
  // ObstacleSet::raycast_2d(origin, direction, max_distance, z, ignore_owner) with the z and ignore_owner
  // given to ObstacleSet::nearby, for a ray within `reach` of the point.
  RayHit raycast_2d(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_distance) const;

 private:
  friend class ObstacleSet;
  static constexpr std::size_t kCapacity = 32;  // far above what fits around a robot; beyond, use the set
  const ObstacleSet* set_ = nullptr;
  double z_ = 0;
  std::int32_t ignore_owner_ = -1;
  bool overflow_ = false;  // too many shapes: raycast_2d asks the whole set
  std::size_t circle_count_ = 0, box_count_ = 0;
  std::array<std::int32_t, kCapacity> circles_{};
  std::array<std::int32_t, kCapacity> boxes_{};
};

class ObstacleSet {
 public:
  // cell_size: grid cell edge, m; a good value is about the longest sensor range.
  explicit ObstacleSet(double cell_size = 1.0);

  void clear();
  void add_circle(const CircleShape& circle);
  void add_box(const BoxShape& box);
  // Call after adding shapes and before queries.
  void build_index();

  // Nearest hit of the 2D ray origin + t * direction (|direction| = 1), t in [0, max_distance], ignoring shapes
  // owned by `ignore_owner`, and only shapes whose vertical extent contains `z`.
  RayHit raycast_2d(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_distance,
                    double z, std::int32_t ignore_owner) const;

  // The circles and boxes a 2D ray at height z lying within `reach` of `center` can hit, except those owned
  // by ignore_owner (see NearbyObstacles).
  NearbyObstacles nearby(const Eigen::Vector2d& center, double reach, double z, std::int32_t ignore_owner) const;

  // True if the 3D segment a-b passes through any shape not owned by ignore_a or ignore_b.
  bool segment_blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::int32_t ignore_a,
                       std::int32_t ignore_b) const;

  const std::vector<CircleShape>& circles() const { return circles_; }
  const std::vector<BoxShape>& boxes() const { return boxes_; }
  // Changes whenever the set does (clear, add_*, build_index): lets a cache of its contents tell it is stale.
  std::uint64_t generation() const { return generation_; }

 private:
  friend class NearbyObstacles;
  friend class SegmentFan;
  // What every query needs of a box, computed once in add_box instead of once per query: its rotation
  // (the same cos and sin each query computed before, so answers are unchanged) and its footprint's
  // axis-aligned bounds, widened by a margin far above the rounding, which let a query far from the box skip
  // it without the exact test.
  struct BoxFrame {
    double cos_yaw = 1, sin_yaw = 0;
    Eigen::Vector2d lo{0, 0}, hi{0, 0};
  };
  double cell_size_;
  std::uint64_t generation_ = 0;
  double index_cell_size_ = 1.0;  // cell_size_, or larger when the circles spread over too many cells
  std::vector<CircleShape> circles_;
  std::vector<BoxShape> boxes_;
  std::vector<BoxFrame> box_frames_;  // parallel to boxes_
  // Uniform grid over circles (boxes are few and tested directly).
  Eigen::Vector2d grid_origin_{0, 0};
  int grid_width_ = 0, grid_height_ = 0;
  // One circle in one cell: what a query needs to decide whether to look at the circle at all, kept in cell
  // order next to its neighbours, so that gathering a neighbourhood reads memory in sequence rather than
  // circles_ at random.
  struct CellEntry {
    double x = 0, y = 0, radius = 0;  // the circle's centre and radius
    std::int32_t circle = 0;          // index in circles_
    std::int32_t first_x = 0, first_y = 0;  // the lowest cell the circle's bounding square covers
  };
  std::vector<std::int32_t> cell_start_;   // CSR layout: circles of cell c are cell_items_[cell_start_[c] .. cell_start_[c+1])
  std::vector<CellEntry> cell_items_;

  // The cells overlapping the square [lo, hi], clamped to the grid (which holds every indexed circle).
  void cells_overlapping(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int& x0, int& y0, int& x1,
                         int& y1) const;
  bool box_blocks_segment(std::size_t box, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
};

// Occlusion of many segments that share one end, the hub (a range-and-bearing receiver and the emitters it
// hears), with the same answers as ObstacleSet::segment_blocked but without walking the grid cells along
// every segment. Every point of a segment from the hub lies in the segment's direction, so the segment can
// only touch a circle whose angular extent, seen from the hub, contains that direction. gather() takes the
// circles within `reach` of the hub from the grid once and files each under the angular sectors (of 32) its
// extent overlaps; blocked() looks at the circles of the segment's sector only, skips those farther than the
// segment is long or off its line, and gives the rest segment_blocked's own exact test. Every skip is
// conservative, with a margin far above the rounding. Reused across hubs, so its storage is allocated once;
// one per thread.
class SegmentFan {
 public:
  // Optional: takes the circles overlapping the rectangle [lo, hi] from the grid once, for several hubs to
  // come (the receivers of one cell of the medium's grid); gather() then filters this short list instead of
  // walking the grid again, for every hub whose reach stays inside the rectangle. Valid until the set changes.
  void gather_region(const ObstacleSet& set, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
  // hub: the shared end; ignore_hub: the owner whose shapes never block (the hub's robot); reach: the
  // longest horizontal length of the segments to come (longer ones are still answered, by
  // ObstacleSet::segment_blocked). The set must outlive the queries and not change meanwhile.
  void gather(const ObstacleSet& set, const Eigen::Vector3d& hub, std::int32_t ignore_hub, double reach);
  // ObstacleSet::segment_blocked(a, hub, ignore_a, ignore_hub).
  bool blocked(const Eigen::Vector3d& a, std::int32_t ignore_a) const;

 private:
  static constexpr int kSectors = 32;  // over the pseudo-angle range [0, 4), 1/8 each
  const ObstacleSet* set_ = nullptr;
  Eigen::Vector3d hub_{0, 0, 0};
  std::int32_t ignore_hub_ = -1;
  double reach_ = -1;  // < 0: nothing gathered, every query goes to the set
  // A gathered circle, with what blocked() needs to rule it out for a segment before the exact test.
  struct Near {
    double dx, dy;            // centre - hub
    double radius;            // |radius| + margin
    double nearest_squared;   // (distance - radius)^2: no segment whose squared length is at most this
                              // touches it; -1 for a circle that covers the hub
    std::int32_t circle;
    std::int32_t owner;       // the circle's, so that an ignored one is skipped without looking it up
  };
  static constexpr int kSectorCapacity = 24;  // circles per sector; the rest of a crowded sector goes to everywhere_
  std::vector<std::int32_t> boxes_;  // the boxes whose bounds come within reach of the hub
  std::vector<Near> everywhere_;     // circles covering the hub, too close to file by direction, or overflow
  std::vector<Near> filed_;          // the circles filed by direction; the sectors hold indices into it
  std::array<int, kSectors> sector_count_{};
  std::array<std::array<std::int32_t, kSectorCapacity>, kSectors> sectors_{};
  // gather_region's circles, as a structure of arrays for gather()'s branch-free distance filter.
  const ObstacleSet* region_set_ = nullptr;
  std::uint64_t region_generation_ = 0;
  Eigen::Vector2d region_lo_{0, 0}, region_hi_{0, 0};
  std::vector<double> region_x_, region_y_, region_radius_;  // centre, |radius|
  std::vector<std::int32_t> region_circle_, region_owner_;
  std::vector<std::int32_t> kept_;  // scratch of gather(): region circles within reach

  // Files one circle (centre - hub = (dx, dy), widened radius, at distance^2 within reach) by direction.
  void file(std::int32_t circle, std::int32_t owner, double dx, double dy, double radius, double distance_squared);
};

}  // namespace swarm::world
