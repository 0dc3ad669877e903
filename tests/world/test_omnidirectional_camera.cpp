// Tests world/sensors/omnidirectional_camera.cpp: blobs of other foot-bots' lit LEDs, with distances and
// angles worked out by hand, range, off and own LEDs, occlusion by walls and by the emitter's own body, the
// blob order and cap, and the emitter grid.
#include "world/sensors/omnidirectional_camera.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace swarm::world {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

LedEmitter emitter(double x, double y, double yaw, std::int32_t owner) {
  LedEmitter e;
  e.position = {x, y};
  e.yaw = yaw;
  e.owner = owner;
  return e;
}

void light(LedEmitter& e, int led, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  e.rgb[3 * led] = r;
  e.rgb[3 * led + 1] = g;
  e.rgb[3 * led + 2] = b;
}

CircleShape body(const LedEmitter& e) {
  CircleShape c;
  c.center = e.position;
  c.radius = 0.085;
  c.z_min = 0;
  c.z_max = 0.146;
  c.owner = e.owner;
  return c;
}

std::vector<Blob> see(const OmnidirectionalCameraParams& camera, const Eigen::Vector2d& at, double yaw,
                      std::int32_t self, const std::vector<LedEmitter>& emitters, const ObstacleSet& occluders) {
  std::vector<const LedEmitter*> candidates;
  for (const LedEmitter& e : emitters) candidates.push_back(&e);
  std::vector<Blob> blobs;
  sense_omnidirectional_camera(camera, default_led_ring(), at, yaw, self, candidates, occluders, blobs);
  return blobs;
}

ObstacleSet empty_world() {
  ObstacleSet set;
  set.build_index();
  return set;
}

TEST(OmnidirectionalCamera, LedRingFollowsArgosFootBot) {
  const LedRingParams ring = default_led_ring();
  // LED 0 at 15 deg, radius 0.09; LED 3 at 105 deg; a robot turned 75 deg puts LED 0 at 90 deg.
  EXPECT_NEAR(led_position(ring, {0, 0}, 0, 0).x(), 0.09 * std::cos(15 * kDeg), 1e-15);
  EXPECT_NEAR(led_position(ring, {0, 0}, 0, 0).y(), 0.09 * std::sin(15 * kDeg), 1e-15);
  EXPECT_NEAR(led_position(ring, {1, 2}, 75 * kDeg, 0).x(), 1.0, 1e-15);
  EXPECT_NEAR(led_position(ring, {1, 2}, 75 * kDeg, 0).y(), 2.09, 1e-15);
  EXPECT_NEAR(led_position(ring, {0, 0}, 0, 3).x(), 0.09 * std::cos(105 * kDeg), 1e-15);
}

// The emitter at (0.5, 0) turned 165 deg puts its LED 0 at 180 deg, (0.41, 0): straight ahead of a camera at the
// origin heading +x, 0.41 m away.
TEST(OmnidirectionalCamera, OneLitLedIsOneBlobWithItsColourDistanceAndAngle) {
  LedEmitter e = emitter(0.5, 0, 165 * kDeg, 1);
  light(e, 0, 255, 0, 0);
  const ObstacleSet none = empty_world();
  const std::vector<Blob> blobs = see(default_omnidirectional_camera(), {0, 0}, 0, 0, {e}, none);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].r, 255);
  EXPECT_EQ(blobs[0].g, 0);
  EXPECT_EQ(blobs[0].b, 0);
  EXPECT_NEAR(blobs[0].distance, 0.41, 1e-12);
  EXPECT_NEAR(blobs[0].angle, 0.0, 1e-12);
  EXPECT_EQ(blobs[0].robot, 1);
  EXPECT_EQ(blobs[0].led, 0);
}

TEST(OmnidirectionalCamera, AnglesAreInTheRobotFrame) {
  LedEmitter e = emitter(0.5, 0, 165 * kDeg, 1);
  light(e, 0, 0, 0, 255);
  const ObstacleSet none = empty_world();
  // Heading +y, the LED straight ahead in the world is on the right: -90 deg. Heading -x: behind, 180 deg.
  const std::vector<Blob> left = see(default_omnidirectional_camera(), {0, 0}, kPi / 2, 0, {e}, none);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_NEAR(left[0].angle, -kPi / 2, 1e-12);
  const std::vector<Blob> back = see(default_omnidirectional_camera(), {0, 0}, kPi, 0, {e}, none);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NEAR(back[0].angle, kPi, 1e-12);
  // From (0.41, -0.3), the LED is 0.3 m straight up the y axis: distance 0.3, angle +90 deg when heading +x.
  const std::vector<Blob> below = see(default_omnidirectional_camera(), {0.41, -0.3}, 0, 0, {e}, none);
  ASSERT_EQ(below.size(), 1u);
  EXPECT_NEAR(below[0].distance, 0.3, 1e-12);
  EXPECT_NEAR(below[0].angle, kPi / 2, 1e-12);
}

TEST(OmnidirectionalCamera, OffLedsOwnLedsAndLedsOutOfRangeAreNotSeen) {
  LedEmitter dark = emitter(0.5, 0, 165 * kDeg, 1);  // every LED black
  LedEmitter self = emitter(0, 0, 0, 0);
  for (int led = 0; led < 12; ++led) light(self, led, 0, 255, 0);
  const ObstacleSet none = empty_world();
  EXPECT_TRUE(see(default_omnidirectional_camera(), {0, 0}, 0, 0, {dark, self}, none).empty());

  LedEmitter e = emitter(0.5, 0, 165 * kDeg, 1);
  light(e, 0, 1, 1, 1);  // dim, but not off
  OmnidirectionalCameraParams camera = default_omnidirectional_camera();
  camera.range = 0.40;
  EXPECT_TRUE(see(camera, {0, 0}, 0, 0, {e}, none).empty());
  camera.range = 0.42;
  EXPECT_EQ(see(camera, {0, 0}, 0, 0, {e}, none).size(), 1u);
}

TEST(OmnidirectionalCamera, DefaultRangeIsArgosApertureGeometry) {
  // tan(70 deg) (0.288699733 - 0.085) = 0.5597 m, rounded to 0.56.
  EXPECT_NEAR(default_omnidirectional_camera().range, std::tan(70 * kDeg) * (0.288699733 - 0.085), 0.001);
}

TEST(OmnidirectionalCamera, TheEmittersOwnBodyHidesItsFarLeds) {
  // LED 0 faces the camera at (0.41, 0); LED 6 faces away at (0.59, 0). The line of sight to LED 6 comes down
  // from 0.2887 m to 0.085 m; over the emitter's far edge (x = 0.585) it is at
  // 0.2887 - 0.2037 * 0.585 / 0.59 = 0.087 m, below the body's top (0.146 m): hidden.
  LedEmitter e = emitter(0.5, 0, 165 * kDeg, 1);
  light(e, 0, 255, 255, 0);
  light(e, 6, 0, 255, 255);
  ObstacleSet bodies;
  bodies.add_circle(body(e));
  bodies.build_index();
  OmnidirectionalCameraParams camera = default_omnidirectional_camera();
  camera.range = 1.0;
  const std::vector<Blob> seen = see(camera, {0, 0}, 0, 0, {e}, bodies);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].led, 0);
  camera.check_occlusions = false;
  const std::vector<Blob> all = see(camera, {0, 0}, 0, 0, {e}, bodies);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].led, 0);
  EXPECT_EQ(all[1].led, 6);
  EXPECT_NEAR(all[1].distance, 0.59, 1e-12);
}

TEST(OmnidirectionalCamera, WallsAndTheCamerasOwnBodyDoNotConfuseEachOther) {
  LedEmitter e = emitter(0.5, 0, 165 * kDeg, 1);
  light(e, 0, 255, 0, 0);
  LedEmitter me = emitter(0, 0, 0, 0);
  ObstacleSet wall;
  BoxShape box;
  box.center = {0.2, 0};
  box.half_extents = {0.01, 1};
  box.z_min = 0;
  box.z_max = 0.5;  // taller than the camera
  wall.add_box(box);
  wall.add_circle(body(me));
  wall.build_index();
  EXPECT_TRUE(see(default_omnidirectional_camera(), {0, 0}, 0, 0, {e}, wall).empty());
  OmnidirectionalCameraParams no_check = default_omnidirectional_camera();
  no_check.check_occlusions = false;
  EXPECT_EQ(see(no_check, {0, 0}, 0, 0, {e}, wall).size(), 1u);
  // Without the wall the camera's own body (around the camera) hides nothing.
  ObstacleSet mine;
  mine.add_circle(body(me));
  mine.build_index();
  EXPECT_EQ(see(default_omnidirectional_camera(), {0, 0}, 0, 0, {e}, mine).size(), 1u);
}

TEST(OmnidirectionalCamera, BlobsAreTheNearestSortedAndCapped) {
  // 10 emitters, every LED lit: 120 LEDs in range; the camera keeps the 64 nearest, nearest first.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coordinate(-1.5, 1.5);
  std::vector<LedEmitter> emitters;
  std::vector<double> distances;
  for (int i = 0; i < 10; ++i) {
    LedEmitter e = emitter(coordinate(rng), coordinate(rng), coordinate(rng), i + 1);
    for (int led = 0; led < 12; ++led) {
      light(e, led, 10, 20, static_cast<std::uint8_t>(led + 1));
      distances.push_back(led_position(default_led_ring(), e.position, e.yaw, led).norm());
    }
    emitters.push_back(e);
  }
  std::sort(distances.begin(), distances.end());
  OmnidirectionalCameraParams camera = default_omnidirectional_camera();
  camera.range = 10;
  camera.check_occlusions = false;
  const ObstacleSet none = empty_world();
  const std::vector<Blob> blobs = see(camera, {0, 0}, 0, 0, emitters, none);
  ASSERT_EQ(blobs.size(), kMaxBlobs);
  for (std::size_t i = 0; i < blobs.size(); ++i) {
    EXPECT_NEAR(blobs[i].distance, distances[i], 1e-12) << i;
    if (i > 0) {
      EXPECT_LE(blobs[i - 1].distance, blobs[i].distance);
    }
    EXPECT_EQ(blobs[i].b, blobs[i].led + 1);
  }
}

TEST(OmnidirectionalCamera, EmitterGridFindsEveryEmitterWithinReach) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coordinate(-20, 20);
  std::vector<LedEmitter> emitters;
  for (int i = 0; i < 500; ++i) emitters.push_back(emitter(coordinate(rng), coordinate(rng), 0, i));
  EmitterGrid grid;
  grid.build(emitters, 0.65);
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector2d center(coordinate(rng), coordinate(rng));
    std::vector<bool> found(emitters.size(), false);
    grid.query(center, 0.65, [&](std::int32_t e) { found[static_cast<std::size_t>(e)] = true; });
    for (std::size_t e = 0; e < emitters.size(); ++e) {
      if ((emitters[e].position - center).norm() <= 0.65) {
        EXPECT_TRUE(found[e]) << q << " " << e;
      }
    }
  }
  EmitterGrid empty;
  empty.build({}, 1);
  int visits = 0;
  empty.query({0, 0}, 1, [&](std::int32_t) { ++visits; });
  EXPECT_EQ(visits, 0);
}

}  // namespace
}  // namespace swarm::world
