#pragma once
// The world as the sensors see it: vertical prisms (robot bodies as circles, boxes as oriented rectangles),
// each with a height, indexed by a uniform grid so a query touches only nearby shapes. Rebuilt from the
// state every tick; sensors get it by const reference.
#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <vector>

namespace swarm::world {

struct CircleShape {
  Eigen::Vector2d center{0, 0};
  double radius = 0;
  double z_min = 0, z_max = 0;   // vertical extent, m
  std::int32_t owner = -1;       // robot index, or -1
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
  std::int32_t owner = -1;                                    // robot index for circles, -1 for boxes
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

  // True if the 3D segment a-b passes through any shape not owned by ignore_a or ignore_b.
  bool segment_blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::int32_t ignore_a,
                       std::int32_t ignore_b) const;

  const std::vector<CircleShape>& circles() const { return circles_; }
  const std::vector<BoxShape>& boxes() const { return boxes_; }

 private:
  double cell_size_;
  double index_cell_size_ = 1.0;  // cell_size_, or larger when the circles spread over too many cells
  std::vector<CircleShape> circles_;
  std::vector<BoxShape> boxes_;
  // Uniform grid over circles (boxes are few and tested directly).
  Eigen::Vector2d grid_origin_{0, 0};
  int grid_width_ = 0, grid_height_ = 0;
  std::vector<std::int32_t> cell_start_;   // CSR layout: circles of cell c are cell_items_[cell_start_[c] .. cell_start_[c+1])
  std::vector<std::int32_t> cell_items_;
};

}  // namespace swarm::world
