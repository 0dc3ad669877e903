// Tests world/sensors/obstacles.cpp: 2D raycasts and 3D segment occlusion against circle and box prisms.
#include "world/sensors/obstacles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace swarm::world {
namespace {

CircleShape circle(double x, double y, double radius, double z_min, double z_max, std::int32_t owner) {
  CircleShape c;
  c.center = {x, y};
  c.radius = radius;
  c.z_min = z_min;
  c.z_max = z_max;
  c.owner = owner;
  return c;
}

BoxShape box(double x, double y, double half_x, double half_y, double yaw, double z_min, double z_max) {
  BoxShape b;
  b.center = {x, y};
  b.half_extents = {half_x, half_y};
  b.yaw = yaw;
  b.z_min = z_min;
  b.z_max = z_max;
  return b;
}

const Eigen::Vector2d kEast(1, 0);

TEST(Obstacles, RayHitsACircleAtTheKnownDistance) {
  ObstacleSet set(0.5);
  set.add_circle(circle(2.0, 0.3, 0.5, 0, 1, 4));
  set.build_index();
  // |(t - 2, -0.3)| = 0.5  ->  t = 2 - sqrt(0.25 - 0.09) = 2 - 0.4 = 1.6
  const RayHit hit = set.raycast_2d({0, 0}, kEast, 5.0, 0.5, -1);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.distance, 1.6, 1e-12);
  EXPECT_EQ(hit.owner, 4);
  // Too short a ray, a ray going the other way, a ray passing beside: misses.
  EXPECT_FALSE(set.raycast_2d({0, 0}, kEast, 1.59, 0.5, -1).hit);
  EXPECT_FALSE(set.raycast_2d({0, 0}, -kEast, 5.0, 0.5, -1).hit);
  EXPECT_FALSE(set.raycast_2d({0, 0.81}, kEast, 5.0, 0.5, -1).hit);
  // Origin inside the circle: distance 0.
  EXPECT_NEAR(set.raycast_2d({2.1, 0.3}, kEast, 5.0, 0.5, -1).distance, 0.0, 1e-15);
}

TEST(Obstacles, RayHitsARotatedBoxAtTheKnownDistance) {
  ObstacleSet set;
  // 1 m x 0.4 m box at (3, 0) turned by 45 degrees. The ray along the x axis goes through its centre; from the
  // centre back along -x, in the box frame the direction is (-cos 45, sin 45), leaving through the y face at
  // s = 0.2 / sin 45 = 0.2 sqrt 2 = 0.282843. So the hit is at 3 - 0.282843 = 2.717157.
  set.add_box(box(3.0, 0.0, 0.5, 0.2, M_PI / 4, 0, 0.5));
  set.build_index();
  const RayHit hit = set.raycast_2d({0, 0}, kEast, 5.0, 0.1, -1);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.distance, 3.0 - 0.2 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(hit.owner, -1);
  // The same box unrotated is hit on its x face at 3 - 0.5 = 2.5.
  ObstacleSet straight;
  straight.add_box(box(3.0, 0.0, 0.5, 0.2, 0, 0, 0.5));
  straight.build_index();
  EXPECT_NEAR(straight.raycast_2d({0, 0}, kEast, 5.0, 0.1, -1).distance, 2.5, 1e-12);
  // Misses: pointing away, too short, above the box, passing beside (a 45 degree box reaches
  // |y| <= (0.5 + 0.2) / sqrt 2 = 0.495 at most).
  EXPECT_FALSE(set.raycast_2d({0, 0}, {0, 1}, 5.0, 0.1, -1).hit);
  EXPECT_FALSE(set.raycast_2d({0, 0}, kEast, 2.7, 0.1, -1).hit);
  EXPECT_FALSE(set.raycast_2d({0, 0}, kEast, 5.0, 0.6, -1).hit);
  EXPECT_FALSE(set.raycast_2d({0, 0.5}, kEast, 5.0, 0.1, -1).hit);
  // An arbitrary direction is normalised: (2, 0) is the same ray.
  EXPECT_NEAR(set.raycast_2d({0, 0}, {2, 0}, 5.0, 0.1, -1).distance, 3.0 - 0.2 * std::sqrt(2.0), 1e-12);
}

TEST(Obstacles, NearestHitIgnoredOwnerAndHeight) {
  ObstacleSet set(0.5);
  set.add_circle(circle(1.0, 0, 0.1, 0, 0.2, 1));   // low robot, front face at 0.9
  set.add_circle(circle(2.0, 0, 0.1, 0, 1.0, 2));   // tall robot, front face at 1.9
  set.add_box(box(3.0, 0, 0.1, 1.0, 0, 0, 2.0));    // wall, face at 2.9
  set.build_index();
  RayHit hit = set.raycast_2d({0, 0}, kEast, 5.0, 0.1, -1);
  EXPECT_NEAR(hit.distance, 0.9, 1e-12);
  EXPECT_EQ(hit.owner, 1);
  hit = set.raycast_2d({0, 0}, kEast, 5.0, 0.1, 1);  // robot 1 ignored
  EXPECT_NEAR(hit.distance, 1.9, 1e-12);
  EXPECT_EQ(hit.owner, 2);
  hit = set.raycast_2d({0, 0}, kEast, 5.0, 0.5, -1);  // above robot 1
  EXPECT_NEAR(hit.distance, 1.9, 1e-12);
  hit = set.raycast_2d({0, 0}, kEast, 5.0, 1.5, -1);  // above both robots, below the wall top
  EXPECT_NEAR(hit.distance, 2.9, 1e-12);
  EXPECT_EQ(hit.owner, -1);
  EXPECT_FALSE(set.raycast_2d({0, 0}, kEast, 5.0, 2.5, -1).hit);  // above everything
}

TEST(Obstacles, SegmentBlockedByABoxUnlessItPassesAbove) {
  ObstacleSet set;
  set.add_box(box(0, 0, 0.5, 0.5, 0.3, 0, 0.5));
  set.build_index();
  EXPECT_TRUE(set.segment_blocked({-2, 0, 0.1}, {2, 0, 0.1}, -1, -1));
  EXPECT_FALSE(set.segment_blocked({-2, 0, 0.6}, {2, 0, 0.6}, -1, -1));  // above the 0.5 m top
  EXPECT_FALSE(set.segment_blocked({-2, 1, 0.1}, {2, 1, 0.1}, -1, -1));  // beside it
  // Sloped, 2 m -> 0 at z = 0 -> 2.0: over the box (|x| <= ~0.6) z >= (2 - 0.6) / 2 = 0.7 > 0.5: clear.
  EXPECT_FALSE(set.segment_blocked({-2, 0, 0.0}, {2, 0, 2.0}, -1, -1));
  // z = 0 -> 1.0: entering the box near x = -0.6 at z = 0.35 < 0.5: blocked.
  EXPECT_TRUE(set.segment_blocked({-2, 0, 0.0}, {2, 0, 1.0}, -1, -1));
  // A segment that stops short of the box.
  EXPECT_FALSE(set.segment_blocked({-2, 0, 0.1}, {-1, 0, 0.1}, -1, -1));
}

TEST(Obstacles, SegmentBlockedByARobotBodyButNotByTheIgnoredOwners) {
  ObstacleSet set(0.5);
  set.add_circle(circle(0, 0, 0.085, 0, 0.2, 0));
  set.add_circle(circle(1, 0, 0.085, 0, 0.2, 1));
  set.add_circle(circle(0.5, 0, 0.085, 0, 0.2, 2));
  set.build_index();
  // From robot 0 to robot 1 at z = 0.1, robot 2 sits in between.
  EXPECT_TRUE(set.segment_blocked({0, 0, 0.1}, {1, 0, 0.1}, 0, 1));
  // Robot 2 ignored (as an endpoint owner): its own body never occludes, nor do 0 and 1.
  EXPECT_FALSE(set.segment_blocked({0, 0, 0.1}, {0.5, 0, 0.1}, 0, 2));
  // Over robot 2's 0.2 m top.
  EXPECT_FALSE(set.segment_blocked({0, 0, 0.3}, {1, 0, 0.3}, 0, 1));
  // A vertical segment inside robot 2's prism, and one outside it.
  EXPECT_TRUE(set.segment_blocked({0.5, 0.05, 0.1}, {0.5, 0.05, 3.0}, -1, -1));
  EXPECT_FALSE(set.segment_blocked({0.5, 0.1, 0.1}, {0.5, 0.1, 3.0}, -1, -1));
  // Passing beside robot 2 at 0.09 m > 0.085 m.
  EXPECT_FALSE(set.segment_blocked({0, 0.09, 0.1}, {1, 0.09, 0.1}, -1, -1));
}

// Independent ray-circle for the comparison below: nearest root of |o + t d - c|^2 = r^2 with t in [0, max].
double reference_ray_circle(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const CircleShape& c) {
  const Eigen::Vector2d f = o - c.center;
  const double b = f.dot(d), cc = f.squaredNorm() - c.radius * c.radius;
  if (cc <= 0) return 0;
  const double disc = b * b - cc;
  if (disc < 0) return INFINITY;
  const double t = -b - std::sqrt(disc);
  return t >= 0 ? t : INFINITY;
}

TEST(Obstacles, GridAnswersEqualBruteForceOnRandomCircles) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> coordinate(-5.0, 5.0), radius(0.05, 0.3), height(0.0, 1.0),
      angle(-M_PI, M_PI), length(0.05, 6.0);
  ObstacleSet grid(0.5);
  ObstacleSet one_cell(1e6);  // a single cell holding every circle: the brute force
  for (int i = 0; i < 200; ++i) {
    const double z0 = height(rng);
    const CircleShape c = circle(coordinate(rng), coordinate(rng), radius(rng), z0, z0 + height(rng), i);
    grid.add_circle(c);
    one_cell.add_circle(c);
  }
  grid.build_index();
  one_cell.build_index();
  int hits = 0, blocked = 0;
  for (int q = 0; q < 3000; ++q) {
    const Eigen::Vector2d origin(1.2 * coordinate(rng), 1.2 * coordinate(rng));  // some start outside
    const double a = angle(rng);
    const Eigen::Vector2d direction(std::cos(a), std::sin(a));
    const double max_distance = length(rng);
    const double z = height(rng);
    const std::int32_t ignore = q % 200;
    // Brute force over every circle.
    double expected = INFINITY;
    for (const CircleShape& c : grid.circles()) {
      if (c.owner == ignore || z < c.z_min || z > c.z_max) continue;
      const double t = reference_ray_circle(origin, direction, c);
      if (t <= max_distance) expected = std::min(expected, t);
    }
    const RayHit hit = grid.raycast_2d(origin, direction, max_distance, z, ignore);
    ASSERT_EQ(hit.hit, std::isfinite(expected)) << "query " << q;
    if (hit.hit) {
      ++hits;
      EXPECT_NEAR(hit.distance, expected, 1e-12) << "query " << q;
    }
    const RayHit brute = one_cell.raycast_2d(origin, direction, max_distance, z, ignore);
    EXPECT_EQ(hit.hit, brute.hit);
    EXPECT_EQ(hit.owner, brute.owner);

    const Eigen::Vector3d from(origin.x(), origin.y(), height(rng));
    const Eigen::Vector3d to(origin.x() + max_distance * direction.x(), origin.y() + max_distance * direction.y(),
                             height(rng));
    const bool grid_blocked = grid.segment_blocked(from, to, ignore, (ignore + 1) % 200);
    EXPECT_EQ(grid_blocked, one_cell.segment_blocked(from, to, ignore, (ignore + 1) % 200)) << "query " << q;
    blocked += grid_blocked;
  }
  // The layout is dense enough that both outcomes are exercised.
  EXPECT_GT(hits, 500);
  EXPECT_GT(blocked, 500);
  EXPECT_LT(blocked, 2900);
}

TEST(Obstacles, ClearEmptiesTheSet) {
  ObstacleSet set;
  set.add_circle(circle(1, 0, 0.1, 0, 1, 0));
  set.add_box(box(3, 0, 0.1, 0.1, 0, 0, 1));
  set.build_index();
  set.clear();
  set.build_index();
  EXPECT_TRUE(set.circles().empty());
  EXPECT_TRUE(set.boxes().empty());
  EXPECT_FALSE(set.raycast_2d({0, 0}, kEast, 5.0, 0.5, -1).hit);
  EXPECT_FALSE(set.segment_blocked({0, 0, 0.5}, {5, 0, 0.5}, -1, -1));
}

}  // namespace
}  // namespace swarm::world
