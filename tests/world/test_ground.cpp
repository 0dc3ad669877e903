// Tests world/sensors/ground.cpp: the floor's brightness under each of the 4 motor ground sensors, against
// values worked out by hand from ARGoS's sensor positions (0.063, +-0.0116) and (-0.063, +-0.0116) m.
#include "world/sensors/ground.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swarm::world {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGray50 = 128.0 / 255.0;  // (0.299 + 0.587 + 0.114) 128 / 255

FloorMarker rectangle(double cx, double cy, double size_x, double size_y, double yaw, double brightness) {
  FloorMarker m;
  m.shape = FloorMarker::Shape::Rectangle;
  m.center = {cx, cy};
  m.half_extents = {size_x / 2, size_y / 2};
  m.yaw = yaw;
  m.brightness = brightness;
  return m;
}

FloorMarker circle(double cx, double cy, double radius, double brightness) {
  FloorMarker m;
  m.shape = FloorMarker::Shape::Circle;
  m.center = {cx, cy};
  m.radius = radius;
  m.brightness = brightness;
  return m;
}

FloorMarker line(double x0, double y0, double x1, double y1, double width, double brightness) {
  FloorMarker m;
  m.shape = FloorMarker::Shape::Line;
  m.from = {x0, y0};
  m.to = {x1, y1};
  m.width = width;
  m.brightness = brightness;
  return m;
}

GroundScan read(const Floor& floor, double x, double y, double yaw) {
  std::mt19937_64 rng(1);
  return sense_ground(default_ground_sensor(), floor, {x, y}, yaw, rng);
}

TEST(Ground, ColourBrightnessIsArgosGreyScale) {
  EXPECT_DOUBLE_EQ(color_brightness(255, 255, 255), 1.0);
  EXPECT_DOUBLE_EQ(color_brightness(0, 0, 0), 0.0);
  EXPECT_DOUBLE_EQ(color_brightness(255, 0, 0), 0.299);
  EXPECT_DOUBLE_EQ(color_brightness(0, 255, 0), 0.587);
  EXPECT_DOUBLE_EQ(color_brightness(0, 0, 255), 0.114);
  EXPECT_NEAR(color_brightness(128, 128, 128), kGray50, 1e-15);
}

TEST(Ground, PlainFloorReadsItsColourEverywhere) {
  Floor floor;
  floor.brightness = kGray50;
  const GroundScan scan = read(floor, 3.2, -1.7, 0.4);
  for (double v : scan) EXPECT_DOUBLE_EQ(v, kGray50);
}

// A black half-plane x >= 0 (a 10 m square centred at (5, 0)): the robot at the origin straddles its edge.
Floor black_half_plane() {
  Floor floor;
  floor.markers.push_back(rectangle(5, 0, 10, 10, 0, 0.0));
  return floor;
}

TEST(Ground, RobotOverAMarkerEdgeSeesItWithItsFrontSensorsOnly) {
  // Heading +x: sensors 0 (0.063, 0.0116) and 3 (0.063, -0.0116) are over black, 1 and 2 (x = -0.063) over white.
  const GroundScan scan = read(black_half_plane(), 0, 0, 0);
  EXPECT_DOUBLE_EQ(scan[0], 0.0);
  EXPECT_DOUBLE_EQ(scan[1], 1.0);
  EXPECT_DOUBLE_EQ(scan[2], 1.0);
  EXPECT_DOUBLE_EQ(scan[3], 0.0);
}

TEST(Ground, RotatedRobotSeesTheEdgeWithTheSensorsNowOnItsSide) {
  // Heading +y (yaw 90 deg): (x, y) in the robot frame is (-y, x) in the world, so sensor 0 is at
  // (-0.0116, 0.063), 1 at (-0.0116, -0.063), 2 at (0.0116, -0.063), 3 at (0.0116, 0.063): 2 and 3 on black.
  const GroundScan scan = read(black_half_plane(), 0, 0, kPi / 2);
  EXPECT_DOUBLE_EQ(scan[0], 1.0);
  EXPECT_DOUBLE_EQ(scan[1], 1.0);
  EXPECT_DOUBLE_EQ(scan[2], 0.0);
  EXPECT_DOUBLE_EQ(scan[3], 0.0);
  // Heading -x: the back sensors are now over black.
  const GroundScan back = read(black_half_plane(), 0, 0, kPi);
  EXPECT_DOUBLE_EQ(back[0], 1.0);
  EXPECT_DOUBLE_EQ(back[1], 0.0);
  EXPECT_DOUBLE_EQ(back[2], 0.0);
  EXPECT_DOUBLE_EQ(back[3], 1.0);
}

TEST(Ground, TranslatedRobotMovesItsSensorsWithIt) {
  // At x = 0.07 even the back sensors (x = 0.07 - 0.063 = 0.007) are over black; at x = -0.07 even the front
  // ones (-0.007) are over white.
  for (double v : read(black_half_plane(), 0.07, 2.0, 0)) EXPECT_DOUBLE_EQ(v, 0.0);
  for (double v : read(black_half_plane(), -0.07, 2.0, 0)) EXPECT_DOUBLE_EQ(v, 1.0);
}

TEST(Ground, LineCoversTheSensorsOnlyWhenWideEnough) {
  // A grey line along the x axis: the sensors are 0.0116 m off it, so a width of 0.02 (half 0.01) misses
  // them all and 0.024 (half 0.012) covers them all.
  Floor narrow;
  narrow.markers.push_back(line(-1, 0, 1, 0, 0.02, kGray50));
  for (double v : read(narrow, 0, 0, 0)) EXPECT_DOUBLE_EQ(v, 1.0);
  Floor wide;
  wide.markers.push_back(line(-1, 0, 1, 0, 0.024, kGray50));
  for (double v : read(wide, 0, 0, 0)) EXPECT_DOUBLE_EQ(v, kGray50);
  // Square ends: the line from x = 0 to 1 covers the front sensors (x = 0.063), not the back ones.
  Floor half;
  half.markers.push_back(line(0, 0, 1, 0, 0.024, 0.0));
  const GroundScan scan = read(half, 0, 0, 0);
  EXPECT_DOUBLE_EQ(scan[0], 0.0);
  EXPECT_DOUBLE_EQ(scan[1], 1.0);
  EXPECT_DOUBLE_EQ(scan[2], 1.0);
  EXPECT_DOUBLE_EQ(scan[3], 0.0);
}

TEST(Ground, CircleUnderOneSensor) {
  Floor floor;
  floor.markers.push_back(circle(0.063, 0.0116, 0.005, 0.25));
  const GroundScan scan = read(floor, 0, 0, 0);
  EXPECT_DOUBLE_EQ(scan[0], 0.25);
  EXPECT_DOUBLE_EQ(scan[1], 1.0);
  EXPECT_DOUBLE_EQ(scan[2], 1.0);
  EXPECT_DOUBLE_EQ(scan[3], 1.0);
}

TEST(Ground, RotatedRectangleAndPaintingOrder) {
  // A 0.2 x 0.02 strip at (1, 0) turned 90 deg covers |x - 1| <= 0.01, |y| <= 0.1.
  const FloorMarker strip = rectangle(1, 0, 0.2, 0.02, kPi / 2, 0.0);
  EXPECT_TRUE(marker_covers(strip, {1.0, 0.09}));
  EXPECT_TRUE(marker_covers(strip, {1.009, -0.09}));
  EXPECT_FALSE(marker_covers(strip, {1.02, 0.0}));
  EXPECT_FALSE(marker_covers(strip, {1.0, 0.11}));
  // A later marker is painted over an earlier one.
  Floor floor;
  floor.markers.push_back(circle(0, 0, 1, 0.0));
  floor.markers.push_back(circle(0, 0, 0.5, 0.5));
  EXPECT_DOUBLE_EQ(floor_brightness(floor, {0.1, 0}), 0.5);
  EXPECT_DOUBLE_EQ(floor_brightness(floor, {0.7, 0}), 0.0);
  EXPECT_DOUBLE_EQ(floor_brightness(floor, {1.5, 0}), 1.0);
}

TEST(Ground, NoiseIsUniformWithinTheLevelAndClampedToTheUnitInterval) {
  GroundSensorParams params = default_ground_sensor();
  params.noise_level = 0.1;
  Floor grey;
  grey.brightness = 0.5;
  Floor white;
  std::mt19937_64 rng(42);
  double grey_sum = 0, white_sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    for (double v : sense_ground(params, grey, {0, 0}, 0, rng)) {
      EXPECT_GE(v, 0.4);
      EXPECT_LE(v, 0.6);
      grey_sum += v;
    }
    for (double v : sense_ground(params, white, {0, 0}, 0, rng)) {
      EXPECT_GE(v, 0.9);
      EXPECT_LE(v, 1.0);
      white_sum += v;
    }
  }
  // Means: 0.5 for grey; for white, half the draws clamp to 1 and the other half average 1 - 0.05: 0.975.
  // Standard errors over 4n draws are below 0.0005; the bounds are several of them.
  EXPECT_NEAR(grey_sum / (4.0 * n), 0.5, 0.002);
  EXPECT_NEAR(white_sum / (4.0 * n), 0.975, 0.002);
}

TEST(Ground, NoiselessReadingDrawsNothing) {
  std::mt19937_64 rng(9);
  const std::mt19937_64 before = rng;
  read(black_half_plane(), 0, 0, 0);
  sense_ground(default_ground_sensor(), black_half_plane(), {0, 0}, 0, rng);
  EXPECT_TRUE(rng == before);
}

}  // namespace
}  // namespace swarm::world
