// Tests world/sensors/proximity.cpp: the 24-ray IR ring and its response curve.
#include "world/sensors/proximity.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swarm::world {
namespace {

constexpr double kBodyRadius = 0.085;

// The documented curve: 1 below 0.009889556 m, else 0.0100527 / (d + 0.000163144).
double curve(double d) { return 0.0100527 / (d + 0.000163144); }

CircleShape robot_body(double x, double y, std::int32_t owner) {
  CircleShape c;
  c.center = {x, y};
  c.radius = kBodyRadius;
  c.z_min = 0;
  c.z_max = 0.15;
  c.owner = owner;
  return c;
}

// A wall 2 m long whose face is at x = 0.135, i.e. 0.05 m in front of a robot at the origin heading +x.
BoxShape wall_in_front() {
  BoxShape b;
  b.center = {0.185, 0};
  b.half_extents = {0.05, 1.0};
  b.z_min = 0;
  b.z_max = 0.3;
  return b;
}

TEST(Proximity, ResponseCurve) {
  const ProximityParams p = default_proximity();
  EXPECT_DOUBLE_EQ(proximity_response(p, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(proximity_response(p, 0.009), 1.0);
  // At the knee the two pieces meet: 0.0100527 / (0.009889556 + 0.000163144) = 0.0100527 / 0.0100527 = 1.
  EXPECT_NEAR(proximity_response(p, 0.009889556), 1.0, 1e-12);
  // 0.0100527 / (0.05 + 0.000163144) = 0.0100527 / 0.050163144 = 0.200400
  EXPECT_NEAR(proximity_response(p, 0.05), 0.2004001185, 1e-9);
  // At the range: 0.0100527 / 0.100163144 = 0.100363 (small but not zero); beyond it, 0.
  EXPECT_NEAR(proximity_response(p, 0.1), 0.1003632634, 1e-9);
  EXPECT_EQ(proximity_response(p, 0.1001), 0.0);
  // Monotone decreasing over the range.
  double previous = 1.0;
  for (double d = 0; d <= 0.1; d += 0.001) {
    const double v = proximity_response(p, d);
    EXPECT_LE(v, previous);
    EXPECT_GT(v, 0.0);
    previous = v;
  }
  // Another range keeps the shape: half the range, half the distance, same value.
  ProximityParams short_range = p;
  short_range.range = 0.05;
  EXPECT_NEAR(proximity_response(short_range, 0.025), proximity_response(p, 0.05), 1e-12);
}

TEST(Proximity, SensorAnglesAreARingCounterClockwiseFromTheHeading) {
  ObstacleSet empty;
  empty.build_index();
  const ProximityScan scan = sense_proximity(default_proximity(), empty, {0, 0}, 0.3, 0);
  // 7.5 deg + i * 15 deg, wrapped to (-pi, pi]: sensor 0 at 7.5 deg, 11 at 172.5, 12 at -172.5, 23 at -7.5.
  EXPECT_NEAR(scan.angle[0], 7.5 * M_PI / 180, 1e-12);
  EXPECT_NEAR(scan.angle[6], 97.5 * M_PI / 180, 1e-12);
  EXPECT_NEAR(scan.angle[11], 172.5 * M_PI / 180, 1e-12);
  EXPECT_NEAR(scan.angle[12], -172.5 * M_PI / 180, 1e-12);
  EXPECT_NEAR(scan.angle[23], -7.5 * M_PI / 180, 1e-12);
  for (double v : scan.value) EXPECT_EQ(v, 0.0);  // nothing in range
}

TEST(Proximity, WallInFront) {
  ObstacleSet set;
  set.add_box(wall_in_front());
  set.add_circle(robot_body(0, 0, 0));  // its own body, ignored
  set.build_index();
  const ProximityScan scan = sense_proximity(default_proximity(), set, {0, 0}, 0, 0);
  // Sensor at angle a starts at 0.085 (cos a, sin a) and reaches x = 0.135 after (0.135 - 0.085 cos a) / cos a:
  //   a = 7.5 deg:  (0.135 - 0.0842728) / 0.9914449 = 0.0511649 -> 0.0100527 / 0.0513280 = 0.195852
  //   a = 22.5 deg: (0.135 - 0.0785298) / 0.9238795 = 0.0611229 -> 0.164029
  //   a = 37.5 deg: (0.135 - 0.0674350) / 0.7933533 = 0.0851638 -> 0.117814
  //   a = 52.5 deg: (0.135 - 0.0517447) / 0.6087614 = 0.1367618 > 0.1 m range -> 0
  EXPECT_NEAR(scan.value[0], 0.195852, 1e-6);
  EXPECT_NEAR(scan.value[23], 0.195852, 1e-6);
  EXPECT_NEAR(scan.value[1], 0.164029, 1e-6);
  EXPECT_NEAR(scan.value[22], 0.164029, 1e-6);
  EXPECT_NEAR(scan.value[2], 0.117814, 1e-6);
  EXPECT_NEAR(scan.value[21], 0.117814, 1e-6);
  EXPECT_NEAR(scan.value[0], curve(0.0511649097), 1e-9);
  for (int i = 3; i <= 20; ++i) EXPECT_EQ(scan.value[static_cast<std::size_t>(i)], 0.0) << "sensor " << i;
}

TEST(Proximity, RobotBeside) {
  ObstacleSet set;
  set.add_circle(robot_body(0, 0, 0));
  set.add_circle(robot_body(0, 0.2, 1));  // 0.03 m gap on the left
  set.build_index();
  const ProximityScan scan = sense_proximity(default_proximity(), set, {0, 0}, 0, 0);
  // Sensor at 82.5 deg: origin o = (0.0110947, 0.0842728), d = (0.1305262, 0.9914449); with f = o - (0, 0.2),
  // b = d.f = -0.1132890, c = |f|^2 - 0.085^2 = 0.0062909, t = -b - sqrt(b^2 - c) = 0.1132890 - 0.0808920
  // = 0.0323970 -> 0.0100527 / 0.0325601 = 0.308743. At 67.5 deg: t = 0.0628011 -> 0.159657.
  // At 52.5 deg the discriminant is negative: a miss.
  EXPECT_NEAR(scan.value[5], 0.308743, 1e-6);
  EXPECT_NEAR(scan.value[6], 0.308743, 1e-6);  // 97.5 deg, mirror image
  EXPECT_NEAR(scan.value[4], 0.159657, 1e-6);
  EXPECT_NEAR(scan.value[7], 0.159657, 1e-6);
  for (int i = 0; i < 24; ++i) {
    if (i >= 4 && i <= 7) continue;
    EXPECT_EQ(scan.value[static_cast<std::size_t>(i)], 0.0) << "sensor " << i;
  }
}

TEST(Proximity, YawShiftsWhichSensorsSee) {
  ObstacleSet set;
  set.add_box(wall_in_front());
  set.add_circle(robot_body(0, 0, 0));
  set.build_index();
  const ProximityScan straight = sense_proximity(default_proximity(), set, {0, 0}, 0, 0);
  // Turned by +90 deg the wall is on the robot's right: sensor k now looks where sensor k + 6 looked
  // (90 deg / 15 deg = 6), so sensors 17 (-97.5 deg) and 18 (-82.5 deg) read what 23 and 0 read.
  const ProximityScan turned = sense_proximity(default_proximity(), set, {0, 0}, M_PI / 2, 0);
  for (std::size_t k = 0; k < 24; ++k) {
    EXPECT_NEAR(turned.value[k], straight.value[(k + 6) % 24], 1e-9) << "sensor " << k;
  }
  EXPECT_NEAR(turned.value[18], 0.195852, 1e-6);
  EXPECT_EQ(turned.value[0], 0.0);
}

TEST(Proximity, OwnBodyIsIgnoredAndOthersAreNot) {
  ObstacleSet set;
  set.add_circle(robot_body(0, 0, 3));
  set.build_index();
  // As robot 3 it sees nothing (its rays start on its own surface and leave it).
  const ProximityScan own = sense_proximity(default_proximity(), set, {0, 0}, 0, 3);
  for (double v : own.value) EXPECT_EQ(v, 0.0);
  // A larger body of another robot around it (overlapping, as after a collision): every ray starts inside
  // that body, distance 0, value 1 all round.
  CircleShape larger = robot_body(0, 0, 4);
  larger.radius = 0.1;
  set.add_circle(larger);
  set.build_index();
  const ProximityScan other = sense_proximity(default_proximity(), set, {0, 0}, 0, 3);
  for (double v : other.value) EXPECT_EQ(v, 1.0);
}

TEST(Proximity, RaysAreCastAtTheSensorHeight) {
  ObstacleSet set;
  BoxShape low = wall_in_front();
  low.z_max = 0.03;  // below the 0.05 m ring
  set.add_box(low);
  set.build_index();
  const ProximityScan scan = sense_proximity(default_proximity(), set, {0, 0}, 0, 0);
  for (double v : scan.value) EXPECT_EQ(v, 0.0);
}

}  // namespace
}  // namespace swarm::world
