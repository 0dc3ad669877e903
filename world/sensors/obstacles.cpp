#include "world/sensors/obstacles.hpp"

#include <algorithm>
#include <cmath>

namespace swarm::world {
namespace {

// Nearest t >= 0 of the unit ray origin + t direction entering the circle (0 when the origin is inside),
// or infinity.
double ray_circle(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, const CircleShape& circle) {
  const Eigen::Vector2d to_origin = origin - circle.center;
  const double c = to_origin.squaredNorm() - circle.radius * circle.radius;
  if (c <= 0) return 0;  // starts inside
  const double b = direction.dot(to_origin);
  if (b >= 0) return std::numeric_limits<double>::infinity();  // outside and moving away
  const double discriminant = b * b - c;
  if (discriminant < 0) return std::numeric_limits<double>::infinity();
  return -b - std::sqrt(discriminant);
}

// Into the box frame: rotate by -yaw about the box centre.
Eigen::Vector2d to_box_frame(const BoxShape& box, const Eigen::Vector2d& world_vector) {
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  return {c * world_vector.x() + s * world_vector.y(), -s * world_vector.x() + c * world_vector.y()};
}

// Liang-Barsky clipping of origin + t direction, t in [t_enter, t_exit], against lo <= x <= hi on one axis.
// Returns false once the interval is empty.
bool clip_slab(double origin, double direction, double lo, double hi, double& t_enter, double& t_exit) {
  if (direction == 0) return origin >= lo && origin <= hi;
  double t0 = (lo - origin) / direction;
  double t1 = (hi - origin) / direction;
  if (t0 > t1) std::swap(t0, t1);
  t_enter = std::max(t_enter, t0);
  t_exit = std::min(t_exit, t1);
  return t_enter <= t_exit;
}

// Nearest t in [0, max_distance] of the ray entering the box (slab method in the box frame), or infinity.
double ray_box(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_distance,
               const BoxShape& box) {
  const Eigen::Vector2d o = to_box_frame(box, origin - box.center);
  const Eigen::Vector2d d = to_box_frame(box, direction);
  double t_enter = 0, t_exit = max_distance;
  if (!clip_slab(o.x(), d.x(), -box.half_extents.x(), box.half_extents.x(), t_enter, t_exit)) {
    return std::numeric_limits<double>::infinity();
  }
  if (!clip_slab(o.y(), d.y(), -box.half_extents.y(), box.half_extents.y(), t_enter, t_exit)) {
    return std::numeric_limits<double>::infinity();
  }
  return t_enter;
}

bool contains_height(double z_min, double z_max, double z) { return z >= z_min && z <= z_max; }

// Does the 3D segment a + t (b - a), t in [0, 1], pass through the vertical circle prism? The 2D part gives
// the parameter interval inside the circle; along it z is linear, so the z range covered is that of its ends.
bool segment_hits_circle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const CircleShape& circle) {
  const Eigen::Vector2d d = (b - a).head<2>();
  const Eigen::Vector2d f = a.head<2>() - circle.center;
  const double qa = d.squaredNorm();
  const double qb = 2 * d.dot(f);
  const double qc = f.squaredNorm() - circle.radius * circle.radius;
  double t0 = 0, t1 = 1;
  if (qa < 1e-24) {
    if (qc >= 0) return false;  // vertical segment outside the circle
  } else {
    const double discriminant = qb * qb - 4 * qa * qc;
    if (discriminant <= 0) return false;  // misses or only grazes
    const double root = std::sqrt(discriminant);
    t0 = std::max(0.0, (-qb - root) / (2 * qa));
    t1 = std::min(1.0, (-qb + root) / (2 * qa));
    if (t0 >= t1) return false;
  }
  const double z0 = a.z() + t0 * (b.z() - a.z());
  const double z1 = a.z() + t1 * (b.z() - a.z());
  return std::min(z0, z1) < circle.z_max && std::max(z0, z1) > circle.z_min;
}

// The same for a box prism: clip in the box frame on x, y and z.
bool segment_hits_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const BoxShape& box) {
  const Eigen::Vector2d o = to_box_frame(box, a.head<2>() - box.center);
  const Eigen::Vector2d d = to_box_frame(box, (b - a).head<2>());
  double t_enter = 0, t_exit = 1;
  if (!clip_slab(o.x(), d.x(), -box.half_extents.x(), box.half_extents.x(), t_enter, t_exit)) return false;
  if (!clip_slab(o.y(), d.y(), -box.half_extents.y(), box.half_extents.y(), t_enter, t_exit)) return false;
  if (!clip_slab(a.z(), b.z() - a.z(), box.z_min, box.z_max, t_enter, t_exit)) return false;
  return t_enter < t_exit;  // a positive length inside, not a touch
}

}  // namespace

ObstacleSet::ObstacleSet(double cell_size) : cell_size_(cell_size > 0 ? cell_size : 1.0) {}

void ObstacleSet::clear() {
  circles_.clear();
  boxes_.clear();
  cell_start_.clear();
  cell_items_.clear();
  grid_width_ = grid_height_ = 0;
}

void ObstacleSet::add_circle(const CircleShape& circle) { circles_.push_back(circle); }

void ObstacleSet::add_box(const BoxShape& box) { boxes_.push_back(box); }

void ObstacleSet::build_index() {
  cell_start_.clear();
  cell_items_.clear();
  grid_width_ = grid_height_ = 0;
  if (circles_.empty()) return;

  // A circle with a non-finite centre or radius cannot be hit; it stays out of the index.
  auto indexable = [](const CircleShape& c) {
    return std::isfinite(c.center.x()) && std::isfinite(c.center.y()) && std::isfinite(c.radius);
  };
  bool any = false;
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  for (const CircleShape& c : circles_) {
    if (!indexable(c)) continue;
    const Eigen::Vector2d extent = Eigen::Vector2d::Constant(std::abs(c.radius));
    lo = any ? lo.cwiseMin(c.center - extent) : Eigen::Vector2d(c.center - extent);
    hi = any ? hi.cwiseMax(c.center + extent) : Eigen::Vector2d(c.center + extent);
    any = true;
  }
  if (!any) return;
  // Keep the grid at most a few cells per circle: a sparse, wide layout gets larger cells.
  index_cell_size_ = cell_size_;
  const double max_cells = 4.0 * static_cast<double>(circles_.size()) + 256;
  auto cells_for = [&](double cell) {
    return (std::floor((hi.x() - lo.x()) / cell) + 1) * (std::floor((hi.y() - lo.y()) / cell) + 1);
  };
  while (cells_for(index_cell_size_) > max_cells) index_cell_size_ *= 2;
  grid_origin_ = lo;
  grid_width_ = static_cast<int>(std::floor((hi.x() - lo.x()) / index_cell_size_)) + 1;
  grid_height_ = static_cast<int>(std::floor((hi.y() - lo.y()) / index_cell_size_)) + 1;

  // CSR in two passes: count the cells each circle's bounding square covers, then fill.
  auto cell_range = [&](const CircleShape& c, int& x0, int& y0, int& x1, int& y1) {
    x0 = std::clamp(static_cast<int>(std::floor((c.center.x() - c.radius - lo.x()) / index_cell_size_)), 0,
                    grid_width_ - 1);
    y0 = std::clamp(static_cast<int>(std::floor((c.center.y() - c.radius - lo.y()) / index_cell_size_)), 0,
                    grid_height_ - 1);
    x1 = std::clamp(static_cast<int>(std::floor((c.center.x() + c.radius - lo.x()) / index_cell_size_)), 0,
                    grid_width_ - 1);
    y1 = std::clamp(static_cast<int>(std::floor((c.center.y() + c.radius - lo.y()) / index_cell_size_)), 0,
                    grid_height_ - 1);
  };
  cell_start_.assign(static_cast<std::size_t>(grid_width_) * grid_height_ + 1, 0);
  for (const CircleShape& c : circles_) {
    if (!indexable(c)) continue;
    int x0, y0, x1, y1;
    cell_range(c, x0, y0, x1, y1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) ++cell_start_[static_cast<std::size_t>(y) * grid_width_ + x + 1];
    }
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  cell_items_.resize(static_cast<std::size_t>(cell_start_.back()));
  std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < circles_.size(); ++i) {
    if (!indexable(circles_[i])) continue;
    int x0, y0, x1, y1;
    cell_range(circles_[i], x0, y0, x1, y1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        cell_items_[static_cast<std::size_t>(fill[static_cast<std::size_t>(y) * grid_width_ + x]++)] =
            static_cast<std::int32_t>(i);
      }
    }
  }
}

// Visits, in order along origin + t direction with t in [0, t_max], the grid cells the segment crosses
// (Amanatides-Woo traversal). visit(cell, t_exit) returns false to stop early.
template <typename Visit>
static void traverse_grid(const Eigen::Vector2d& grid_origin, double cell, int width, int height,
                          const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double t_max,
                          Visit&& visit) {
  if (width <= 0 || height <= 0) return;
  double t_enter = 0, t_exit = t_max;
  if (!clip_slab(origin.x(), direction.x(), grid_origin.x(), grid_origin.x() + width * cell, t_enter, t_exit)) {
    return;
  }
  if (!clip_slab(origin.y(), direction.y(), grid_origin.y(), grid_origin.y() + height * cell, t_enter,
                 t_exit)) {
    return;
  }
  const Eigen::Vector2d start = origin + direction * t_enter - grid_origin;
  int ix = std::clamp(static_cast<int>(std::floor(start.x() / cell)), 0, width - 1);
  int iy = std::clamp(static_cast<int>(std::floor(start.y() / cell)), 0, height - 1);
  const int step_x = direction.x() > 0 ? 1 : (direction.x() < 0 ? -1 : 0);
  const int step_y = direction.y() > 0 ? 1 : (direction.y() < 0 ? -1 : 0);
  const double inf = std::numeric_limits<double>::infinity();
  // t at which the segment crosses the next vertical / horizontal cell boundary, and per cell.
  auto first_crossing = [&](int index, int step, double o, double d) {
    if (step == 0) return inf;
    const double boundary = (step > 0 ? index + 1 : index) * cell;
    return (boundary - o) / d;
  };
  const Eigen::Vector2d local_origin = origin - grid_origin;
  double next_x = first_crossing(ix, step_x, local_origin.x(), direction.x());
  double next_y = first_crossing(iy, step_y, local_origin.y(), direction.y());
  const double delta_x = step_x != 0 ? cell / std::abs(direction.x()) : inf;
  const double delta_y = step_y != 0 ? cell / std::abs(direction.y()) : inf;
  while (true) {
    const double leave = std::min({next_x, next_y, t_exit});
    if (!visit(static_cast<std::size_t>(iy) * width + ix, leave)) return;
    if (leave >= t_exit) return;
    if (next_x < next_y) {
      ix += step_x;
      next_x += delta_x;
    } else {
      iy += step_y;
      next_y += delta_y;
    }
    if (ix < 0 || iy < 0 || ix >= width || iy >= height) return;
  }
}

RayHit ObstacleSet::raycast_2d(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                               double max_distance, double z, std::int32_t ignore_owner) const {
  RayHit best;
  const double length = direction.norm();
  if (!(length > 0) || !(max_distance >= 0)) return best;
  const Eigen::Vector2d unit = direction / length;

  auto consider = [&](double t, std::int32_t owner) {
    if (t <= max_distance && t < best.distance) {
      best.hit = true;
      best.distance = t;
      best.owner = owner;
    }
  };
  traverse_grid(grid_origin_, index_cell_size_, grid_width_, grid_height_, origin, unit, max_distance,
                [&](std::size_t cell, double t_leave) {
                  for (std::int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
                    const CircleShape& c = circles_[static_cast<std::size_t>(cell_items_[static_cast<std::size_t>(k)])];
                    if (c.owner == ignore_owner && ignore_owner >= 0) continue;
                    if (!contains_height(c.z_min, c.z_max, z)) continue;
                    consider(ray_circle(origin, unit, c), c.owner);
                  }
                  // Every circle the ray meets before t_leave is in a cell already visited.
                  return !(best.hit && best.distance <= t_leave);
                });
  for (const BoxShape& box : boxes_) {
    if (!contains_height(box.z_min, box.z_max, z)) continue;
    consider(ray_box(origin, unit, max_distance, box), -1);
  }
  return best;
}

bool ObstacleSet::segment_blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::int32_t ignore_a,
                                  std::int32_t ignore_b) const {
  for (const BoxShape& box : boxes_) {
    if (segment_hits_box(a, b, box)) return true;
  }
  auto ignored = [&](std::int32_t owner) { return owner >= 0 && (owner == ignore_a || owner == ignore_b); };
  bool blocked = false;
  traverse_grid(grid_origin_, index_cell_size_, grid_width_, grid_height_, a.head<2>(),
                Eigen::Vector2d((b - a).head<2>()), 1.0, [&](std::size_t cell, double) {
                  for (std::int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
                    const CircleShape& c = circles_[static_cast<std::size_t>(cell_items_[static_cast<std::size_t>(k)])];
                    if (ignored(c.owner)) continue;
                    if (segment_hits_circle(a, b, c)) {
                      blocked = true;
                      return false;
                    }
                  }
                  return true;
                });
  return blocked;
}

}  // namespace swarm::world
