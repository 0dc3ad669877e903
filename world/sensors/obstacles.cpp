#include "world/sensors/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

// Into the box frame: rotate by -yaw about the box centre (c, s = cos yaw, sin yaw).
Eigen::Vector2d to_box_frame(double c, double s, const Eigen::Vector2d& world_vector) {
  return {c * world_vector.x() + s * world_vector.y(), -s * world_vector.x() + c * world_vector.y()};
}

// The widening of every conservative bound below (box bounds, query squares, circle radii in the skip tests):
// far above the rounding of the exact tests (about 1e-16 of the coordinates), so a shape a bound rules out
// cannot be hit whatever the rounding, and far below anything a sensor resolves.
double bounds_margin(const Eigen::Vector2d& center, const Eigen::Vector2d& extent) {
  return 1e-6 * (1.0 + center.cwiseAbs().maxCoeff() + extent.maxCoeff());
}

// True when the axis-aligned rectangle [lo, hi] and [other_lo, other_hi] are certainly apart. NaN bounds
// never count as apart, so a malformed shape still goes through the exact test.
bool bounds_apart(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, const Eigen::Vector2d& other_lo,
                  const Eigen::Vector2d& other_hi) {
  return hi.x() < other_lo.x() || lo.x() > other_hi.x() || hi.y() < other_lo.y() || lo.y() > other_hi.y();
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
               const BoxShape& box, double c, double s) {
  const Eigen::Vector2d o = to_box_frame(c, s, origin - box.center);
  const Eigen::Vector2d d = to_box_frame(c, s, direction);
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
bool segment_hits_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const BoxShape& box, double c,
                      double s) {
  const Eigen::Vector2d o = to_box_frame(c, s, a.head<2>() - box.center);
  const Eigen::Vector2d d = to_box_frame(c, s, (b - a).head<2>());
  double t_enter = 0, t_exit = 1;
  if (!clip_slab(o.x(), d.x(), -box.half_extents.x(), box.half_extents.x(), t_enter, t_exit)) return false;
  if (!clip_slab(o.y(), d.y(), -box.half_extents.y(), box.half_extents.y(), t_enter, t_exit)) return false;
  if (!clip_slab(a.z(), b.z() - a.z(), box.z_min, box.z_max, t_enter, t_exit)) return false;
  return t_enter < t_exit;  // a positive length inside, not a touch
}

}  // namespace

ObstacleSet::ObstacleSet(double cell_size) : cell_size_(cell_size > 0 ? cell_size : 1.0) {}

void ObstacleSet::clear() {
  ++generation_;
  circles_.clear();
  boxes_.clear();
  box_frames_.clear();
  cell_start_.clear();
  cell_items_.clear();
  grid_width_ = grid_height_ = 0;
}

void ObstacleSet::add_circle(const CircleShape& circle) {
  ++generation_;
  circles_.push_back(circle);
}

void ObstacleSet::add_box(const BoxShape& box) {
  ++generation_;
  boxes_.push_back(box);
  BoxFrame frame;
  frame.cos_yaw = std::cos(box.yaw);
  frame.sin_yaw = std::sin(box.yaw);
  // The rotated footprint's half widths along x and y (|half extents| as clip_slab treats a negative one).
  const double hx = std::abs(box.half_extents.x()), hy = std::abs(box.half_extents.y());
  const Eigen::Vector2d extent(std::abs(frame.cos_yaw) * hx + std::abs(frame.sin_yaw) * hy,
                               std::abs(frame.sin_yaw) * hx + std::abs(frame.cos_yaw) * hy);
  const double margin = bounds_margin(box.center, extent);
  frame.lo = box.center - extent - Eigen::Vector2d::Constant(margin);
  frame.hi = box.center + extent + Eigen::Vector2d::Constant(margin);
  box_frames_.push_back(frame);
}

void ObstacleSet::build_index() {
  ++generation_;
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
    const CircleShape& c = circles_[i];
    if (!indexable(c)) continue;
    int x0, y0, x1, y1;
    cell_range(c, x0, y0, x1, y1);
    CellEntry entry;
    entry.x = c.center.x();
    entry.y = c.center.y();
    entry.radius = c.radius;
    entry.circle = static_cast<std::int32_t>(i);
    entry.first_x = x0;
    entry.first_y = y0;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        cell_items_[static_cast<std::size_t>(fill[static_cast<std::size_t>(y) * grid_width_ + x]++)] = entry;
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
                    const CircleShape& c = circles_[static_cast<std::size_t>(cell_items_[static_cast<std::size_t>(k)].circle)];
                    if (c.owner == ignore_owner && ignore_owner >= 0) continue;
                    if (!contains_height(c.z_min, c.z_max, z)) continue;
                    consider(ray_circle(origin, unit, c), c.owner);
                  }
                  // Every circle the ray meets before t_leave is in a cell already visited.
                  return !(best.hit && best.distance <= t_leave);
                });
  // The ray's bounds, to skip the boxes far from it (an unbounded ray is tested against all of them).
  const bool bounded = std::isfinite(max_distance) && std::isfinite(origin.x()) && std::isfinite(origin.y());
  const Eigen::Vector2d end = origin + unit * (bounded ? max_distance : 0.0);
  const Eigen::Vector2d ray_lo = origin.cwiseMin(end), ray_hi = origin.cwiseMax(end);
  for (std::size_t i = 0; i < boxes_.size(); ++i) {
    const BoxShape& box = boxes_[i];
    const BoxFrame& frame = box_frames_[i];
    if (!contains_height(box.z_min, box.z_max, z)) continue;
    if (bounded && bounds_apart(ray_lo, ray_hi, frame.lo, frame.hi)) continue;
    consider(ray_box(origin, unit, max_distance, box, frame.cos_yaw, frame.sin_yaw), -1);
  }
  return best;
}

NearbyObstacles ObstacleSet::nearby(const Eigen::Vector2d& center, double reach, double z,
                                    std::int32_t ignore_owner) const {
  NearbyObstacles nearby;
  nearby.set_ = this;
  nearby.z_ = z;
  nearby.ignore_owner_ = ignore_owner;
  if (!std::isfinite(center.x()) || !std::isfinite(center.y()) || !(reach >= 0) || !std::isfinite(reach)) {
    nearby.overflow_ = true;  // nothing to gather around: every ray asks the whole set
    return nearby;
  }
  const double margin = bounds_margin(center, Eigen::Vector2d::Constant(reach));
  const Eigen::Vector2d lo = center - Eigen::Vector2d::Constant(reach + margin);
  const Eigen::Vector2d hi = center + Eigen::Vector2d::Constant(reach + margin);
  for (std::size_t i = 0; i < boxes_.size(); ++i) {
    if (!contains_height(boxes_[i].z_min, boxes_[i].z_max, z)) continue;
    if (bounds_apart(lo, hi, box_frames_[i].lo, box_frames_[i].hi)) continue;
    if (nearby.box_count_ == NearbyObstacles::kCapacity) {
      nearby.overflow_ = true;
      return nearby;
    }
    nearby.boxes_[nearby.box_count_++] = static_cast<std::int32_t>(i);
  }
  if (grid_width_ <= 0 || grid_height_ <= 0) return nearby;
  // A circle that a ray inside the square meets covers the meeting point, so it is indexed in one of the
  // cells the square overlaps.
  int x0, y0, x1, y1;
  cells_overlapping(lo, hi, x0, y0, x1, y1);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::size_t cell = static_cast<std::size_t>(y) * grid_width_ + x;
      for (std::int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const CellEntry& entry = cell_items_[static_cast<std::size_t>(k)];
        // A circle indexed in several of these cells is taken in the first of them only.
        if (x != std::max(entry.first_x, x0) || y != std::max(entry.first_y, y0)) continue;
        // Only a circle reaching into the disc of radius `reach` can be hit by a ray inside it.
        const double within = reach + std::abs(entry.radius) + margin;
        const double dx = entry.x - center.x(), dy = entry.y - center.y();
        if (dx * dx + dy * dy > within * within) continue;
        const CircleShape& c = circles_[static_cast<std::size_t>(entry.circle)];
        if (c.owner == ignore_owner && ignore_owner >= 0) continue;
        if (!contains_height(c.z_min, c.z_max, z)) continue;
        const std::int32_t index = entry.circle;
        if (nearby.circle_count_ == NearbyObstacles::kCapacity) {
          nearby.overflow_ = true;
          return nearby;
        }
        nearby.circles_[nearby.circle_count_++] = index;
      }
    }
  }
  return nearby;
}

RayHit NearbyObstacles::raycast_2d(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                                   double max_distance) const {
  if (overflow_) return set_->raycast_2d(origin, direction, max_distance, z_, ignore_owner_);
  // The same arithmetic as ObstacleSet::raycast_2d on the same shapes (height and owner already filtered),
  // so the same nearest distance.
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
  for (std::size_t i = 0; i < circle_count_; ++i) {
    const CircleShape& c = set_->circles_[static_cast<std::size_t>(circles_[i])];
    consider(ray_circle(origin, unit, c), c.owner);
  }
  for (std::size_t i = 0; i < box_count_; ++i) {
    const auto b = static_cast<std::size_t>(boxes_[i]);
    const ObstacleSet::BoxFrame& frame = set_->box_frames_[b];
    consider(ray_box(origin, unit, max_distance, set_->boxes_[b], frame.cos_yaw, frame.sin_yaw), -1);
  }
  return best;
}

void ObstacleSet::cells_overlapping(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int& x0, int& y0,
                                    int& x1, int& y1) const {
  auto cell_index = [&](double coordinate, double origin, int cells) {
    return static_cast<int>(std::clamp(std::floor((coordinate - origin) / index_cell_size_), 0.0, cells - 1.0));
  };
  x0 = cell_index(lo.x(), grid_origin_.x(), grid_width_);
  x1 = cell_index(hi.x(), grid_origin_.x(), grid_width_);
  y0 = cell_index(lo.y(), grid_origin_.y(), grid_height_);
  y1 = cell_index(hi.y(), grid_origin_.y(), grid_height_);
}

bool ObstacleSet::box_blocks_segment(std::size_t box, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  // The segment's bounds, to skip a box far from it (both ends must be finite for them to mean anything).
  const BoxFrame& frame = box_frames_[box];
  if (a.head<2>().allFinite() && b.head<2>().allFinite() &&
      bounds_apart(a.head<2>().cwiseMin(b.head<2>()), a.head<2>().cwiseMax(b.head<2>()), frame.lo, frame.hi)) {
    return false;
  }
  return segment_hits_box(a, b, boxes_[box], frame.cos_yaw, frame.sin_yaw);
}

bool ObstacleSet::segment_blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::int32_t ignore_a,
                                  std::int32_t ignore_b) const {
  for (std::size_t i = 0; i < boxes_.size(); ++i) {
    if (box_blocks_segment(i, a, b)) return true;
  }
  auto ignored = [&](std::int32_t owner) { return owner >= 0 && (owner == ignore_a || owner == ignore_b); };
  bool blocked = false;
  traverse_grid(grid_origin_, index_cell_size_, grid_width_, grid_height_, a.head<2>(),
                Eigen::Vector2d((b - a).head<2>()), 1.0, [&](std::size_t cell, double) {
                  for (std::int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
                    const CircleShape& c = circles_[static_cast<std::size_t>(cell_items_[static_cast<std::size_t>(k)].circle)];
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

namespace {

// A cheap stand-in for atan2 (the "diamond angle"): maps the direction of (x, y) != 0 to [0, 4), increasing
// counter-clockwise from +x like the angle, and changing by at most as much as the angle does (its
// derivative with respect to the angle is 1 / (|cos| + |sin|)^2, in [1/2, 1]).
double pseudo_angle(double x, double y) {
  const double p = y / (std::abs(x) + std::abs(y));  // [-1, 1]
  if (x >= 0) return y >= 0 ? p : 4 + p;
  return 2 - p;
}

}  // namespace

void SegmentFan::gather_region(const ObstacleSet& set, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  region_set_ = nullptr;
  region_x_.clear();
  region_y_.clear();
  region_radius_.clear();
  region_circle_.clear();
  region_owner_.clear();
  if (!lo.allFinite() || !hi.allFinite() || set.grid_width_ <= 0 || set.grid_height_ <= 0) return;
  region_set_ = &set;
  region_generation_ = set.generation();
  region_lo_ = lo;
  region_hi_ = hi;
  int x0, y0, x1, y1;
  set.cells_overlapping(lo, hi, x0, y0, x1, y1);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::size_t cell = static_cast<std::size_t>(y) * set.grid_width_ + x;
      for (std::int32_t k = set.cell_start_[cell]; k < set.cell_start_[cell + 1]; ++k) {
        const ObstacleSet::CellEntry& entry = set.cell_items_[static_cast<std::size_t>(k)];
        // A circle indexed in several of these cells is taken in the first of them only.
        if (x != std::max(entry.first_x, x0) || y != std::max(entry.first_y, y0)) continue;
        region_x_.push_back(entry.x);
        region_y_.push_back(entry.y);
        region_radius_.push_back(std::abs(entry.radius));
        region_circle_.push_back(entry.circle);
        region_owner_.push_back(set.circles_[static_cast<std::size_t>(entry.circle)].owner);
      }
    }
  }
}

void SegmentFan::file(std::int32_t circle, std::int32_t owner, double dx, double dy, double radius,
                      double distance_squared) {
  const double distance = std::sqrt(distance_squared);
  const double nearest = distance - radius;
  const Near near{dx, dy, radius, nearest > 0 ? nearest * nearest : -1.0, circle, owner};
  // Seen from the hub the circle spans the angles within asin(radius / distance) <= pi/2 radius / distance
  // of its centre's; in pseudo-angle at most as much. Too wide (or covering the hub): it is tested against
  // every segment.
  const double half_width = distance > radius ? M_PI / 2 * radius / distance : 2.0;
  if (half_width >= 0.5) {
    everywhere_.push_back(near);
    return;
  }
  const double direction = pseudo_angle(dx, dy);
  // Sector s covers pseudo-angles [s/8, (s+1)/8); the extent may run below 0 or past 4, wrapped by the & (a
  // power of two of sectors). The arguments are > -4 and < 36, so shifted by 8 truncation is floor.
  static_assert((kSectors & (kSectors - 1)) == 0, "a power of two, so that & wraps negative sectors too");
  const int first = static_cast<int>((direction - half_width) * 8 + 8) - 8;
  const int last = static_cast<int>((direction + half_width) * 8 + 8) - 8;
  const auto index = static_cast<std::int32_t>(filed_.size());
  filed_.push_back(near);
  for (int s = first; s <= last; ++s) {
    const auto sector = static_cast<std::size_t>(s & (kSectors - 1));
    int& count = sector_count_[sector];
    if (count < kSectorCapacity) {
      sectors_[sector][static_cast<std::size_t>(count++)] = index;
    } else {
      everywhere_.push_back(near);  // a crowded sector: tested against every segment (twice is harmless)
    }
  }
}

void SegmentFan::gather(const ObstacleSet& set, const Eigen::Vector3d& hub, std::int32_t ignore_hub,
                        double reach) {
  set_ = &set;
  hub_ = hub;
  ignore_hub_ = ignore_hub;
  reach_ = -1;
  boxes_.clear();
  everywhere_.clear();
  filed_.clear();
  sector_count_.fill(0);
  if (!hub.head<2>().allFinite() || !(reach >= 0) || !std::isfinite(reach)) return;
  reach_ = reach;
  const Eigen::Vector2d center = hub.head<2>();
  // The margin widens every circle: it covers the rounding of everything below and of the exact test.
  const double margin = bounds_margin(center, Eigen::Vector2d::Constant(reach));
  const Eigen::Vector2d lo = center - Eigen::Vector2d::Constant(reach + margin);
  const Eigen::Vector2d hi = center + Eigen::Vector2d::Constant(reach + margin);
  for (std::size_t i = 0; i < set.boxes_.size(); ++i) {
    const ObstacleSet::BoxFrame& frame = set.box_frames_[i];
    if (!bounds_apart(lo, hi, frame.lo, frame.hi)) boxes_.push_back(static_cast<std::int32_t>(i));
  }
  // Only a circle reaching into the disc of radius `reach` can touch a segment inside it; the hub's own
  // shapes never block (segment_blocked ignores them), so they are left out here already.
  if (region_set_ == &set && region_generation_ == set.generation() && lo.x() >= region_lo_.x() &&
      lo.y() >= region_lo_.y() && hi.x() <= region_hi_.x() && hi.y() <= region_hi_.y()) {
    // The square around the hub lies inside the region, so every circle meeting it is in the region's list.
    // A branch-free pass keeps those within reach, then they are filed.
    const std::size_t count = region_circle_.size();
    kept_.resize(count);
    std::size_t kept = 0;
    for (std::size_t k = 0; k < count; ++k) {
      const double dx = region_x_[k] - center.x(), dy = region_y_[k] - center.y();
      const double within = reach + region_radius_[k] + margin;
      kept_[kept] = static_cast<std::int32_t>(k);
      kept += static_cast<std::size_t>(dx * dx + dy * dy <= within * within);
    }
    for (std::size_t n = 0; n < kept; ++n) {
      const auto k = static_cast<std::size_t>(kept_[n]);
      if (ignore_hub >= 0 && region_owner_[k] == ignore_hub) continue;
      const double dx = region_x_[k] - center.x(), dy = region_y_[k] - center.y();
      file(region_circle_[k], region_owner_[k], dx, dy, region_radius_[k] + margin, dx * dx + dy * dy);
    }
  } else if (set.grid_width_ > 0 && set.grid_height_ > 0) {
    // A circle a segment inside the square touches covers the touching point, so it is indexed in one of
    // the cells the square overlaps.
    int x0, y0, x1, y1;
    set.cells_overlapping(lo, hi, x0, y0, x1, y1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const std::size_t cell = static_cast<std::size_t>(y) * set.grid_width_ + x;
        for (std::int32_t k = set.cell_start_[cell]; k < set.cell_start_[cell + 1]; ++k) {
          const ObstacleSet::CellEntry& entry = set.cell_items_[static_cast<std::size_t>(k)];
          // A circle indexed in several of these cells is taken in the first of them only.
          if (x != std::max(entry.first_x, x0) || y != std::max(entry.first_y, y0)) continue;
          const double radius = std::abs(entry.radius) + margin;
          const double dx = entry.x - center.x(), dy = entry.y - center.y();
          const double distance_squared = dx * dx + dy * dy;
          if (distance_squared > (reach + radius) * (reach + radius)) continue;
          const std::int32_t owner = set.circles_[static_cast<std::size_t>(entry.circle)].owner;
          if (ignore_hub >= 0 && owner == ignore_hub) continue;
          file(entry.circle, owner, dx, dy, radius, distance_squared);
        }
      }
    }
  }
}

bool SegmentFan::blocked(const Eigen::Vector3d& a, std::int32_t ignore_a) const {
  const std::int32_t ignore_hub = ignore_hub_;
  const Eigen::Vector2d u = a.head<2>() - hub_.head<2>();  // the segment, from the hub
  const double length_squared = u.squaredNorm();
  // Outside what was gathered, or (almost) vertical, without a direction to file it by: the set answers the
  // general way.
  if (reach_ < 0 || !(length_squared <= reach_ * reach_) || length_squared < 1e-20) {
    return set_->segment_blocked(a, hub_, ignore_a, ignore_hub);
  }
  for (const std::int32_t box : boxes_) {
    if (set_->box_blocks_segment(static_cast<std::size_t>(box), a, hub_)) return true;
  }
  // A circle can only touch the segment if some of it is nearer to the hub than the segment is long and its
  // centre is within `radius` of the segment's line (|cross| / length < radius); both with the margin in
  // radius. The rest gets the exact test of segment_blocked, with the segment the same way round (a to the
  // hub).
  auto hits = [&](const Near& near) {
    // nearest >= length, squared (both sides >= 0; a circle covering the hub has -1 and is never skipped).
    if (near.nearest_squared >= length_squared) return false;
    const double cross = near.dx * u.y() - near.dy * u.x();
    if (cross * cross >= near.radius * near.radius * length_squared) return false;
    if (near.owner >= 0 && (near.owner == ignore_a || near.owner == ignore_hub)) return false;
    return segment_hits_circle(a, hub_, set_->circles_[static_cast<std::size_t>(near.circle)]);
  };
  for (const Near& near : everywhere_) {
    if (hits(near)) return true;
  }
  // The sector of the segment's direction (a pseudo-angle of 4 - epsilon may round to 4: sector 0 again).
  const auto sector = static_cast<std::size_t>(static_cast<int>(pseudo_angle(u.x(), u.y()) * 8) & (kSectors - 1));
  for (int k = 0; k < sector_count_[sector]; ++k) {
    if (hits(filed_[static_cast<std::size_t>(sectors_[sector][static_cast<std::size_t>(k)])])) return true;
  }
  return false;
}

}  // namespace swarm::world
