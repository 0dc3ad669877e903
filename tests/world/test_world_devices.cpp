// Tests the issue-3 devices inside world/world.cpp, driven in-process: the ground sensors over the scenario's
// floor, LEDs set by commands and seen by another robot's omnidirectional camera from the next tick, LEDs off
// when a robot dies, cylinders as Box2D walls, proximity targets and range-and-bearing occluders, the leds.csv
// writer (world/server/led_log.cpp) and the --list text (world/catalog.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/catalog.hpp"
#include "scenario/scenario.hpp"
#include "world/catalog.hpp"
#include "world/server/led_log.hpp"
#include "world/world.hpp"

namespace swarm::world {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFootBotRadius = 0.085;

scenario::RobotDef foot_bot(const std::string& id, double x, double y, double yaw, const std::string& controller) {
  scenario::RobotDef robot;
  robot.id = id;
  robot.kind = scenario::RobotKind::FootBot;
  robot.position = {x, y, 0};
  robot.yaw = yaw;
  robot.controller = controller;
  return robot;
}

// Controllers "plain" (no camera) and "cam" (camera with the default range), in an open 20 m arena.
scenario::Scenario arena(std::vector<scenario::RobotDef> robots) {
  scenario::Scenario s;
  s.file = "test_world_devices";
  s.experiment.ticks_per_second = 10;
  s.experiment.random_seed = 11;
  s.arena.size = {20, 20, 5};
  s.arena.center = {0, 0, 2.5};
  scenario::ControllerDef plain;
  plain.id = "plain";
  plain.name = "spring_damper_line";
  scenario::ControllerDef cam = plain;
  cam.id = "cam";
  cam.camera.enabled = true;
  s.controllers = {plain, cam};
  s.robots = std::move(robots);
  s.rab.present = true;
  return s;
}

scenario::CylinderDef cylinder(const std::string& id, double x, double y, double radius) {
  scenario::CylinderDef c;
  c.id = id;
  c.position = {x, y, 0};
  c.radius = radius;
  c.height = 0.5;
  return c;
}

FootBotCommandIn lit(int led, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  FootBotCommandIn command;
  command.leds[3 * led] = r;
  command.leds[3 * led + 1] = g;
  command.leds[3 * led + 2] = b;
  return command;
}

TEST(WorldGround, GroundSensorsReadTheScenarioFloor) {
  scenario::Scenario s = arena({foot_bot("fb0", 0, 0, 0, "plain"), foot_bot("fb1", 2, 0, 0, "plain")});
  s.arena.floor.color = {128, 128, 128};
  scenario::FloorMarkerDef spot;
  spot.shape = scenario::FloorMarkerDef::Shape::Circle;
  spot.center = {0, 0};
  spot.radius = 0.2;
  spot.color = {0, 0, 0};
  s.arena.floor.markers.push_back(spot);
  World world(s);
  for (double v : world.foot_bot_senses(0).ground) EXPECT_DOUBLE_EQ(v, 0.0);
  for (double v : world.foot_bot_senses(1).ground) EXPECT_DOUBLE_EQ(v, 128.0 / 255.0);
}

TEST(WorldGround, GroundNoiseIsPerRobotAndReproducible) {
  auto run = [] {
    scenario::Scenario s = arena({foot_bot("fb0", 0, 0, 0, "plain"), foot_bot("fb1", 2, 0, 0, "plain")});
    s.controllers[0].ground.noise_level = 0.2;
    s.arena.floor.color = {128, 128, 128};
    World world(s);
    std::vector<double> readings;
    for (int t = 0; t < 20; ++t) {
      for (std::size_t i = 0; i < 2; ++i) {
        for (double v : world.foot_bot_senses(i).ground) readings.push_back(v);
      }
      world.step();
    }
    return readings;
  };
  const std::vector<double> first = run();
  EXPECT_EQ(first, run());
  double lo = 1, hi = 0;
  for (double v : first) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    EXPECT_NEAR(v, 128.0 / 255.0, 0.2);
  }
  EXPECT_GT(hi - lo, 0.1) << "noise_level 0.2 should spread the readings";
}

// fb1 at (0.5, 0) turned 165 deg puts its LED 0 straight in front of fb0, 0.41 m away (see
// test_omnidirectional_camera.cpp).
TEST(WorldCamera, LedsSetByACommandAreSeenFromTheNextTick) {
  World world(arena({foot_bot("fb0", 0, 0, 0, "cam"), foot_bot("fb1", 0.5, 0, 165 * kPi / 180, "plain")}));
  EXPECT_TRUE(world.foot_bot_senses(0).camera.empty());
  world.set_command(1, lit(0, 255, 0, 0));
  EXPECT_TRUE(world.foot_bot_senses(0).camera.empty()) << "a command shows only after the step";
  world.step();
  const std::vector<Blob>& blobs = world.foot_bot_senses(0).camera;
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].r, 255);
  EXPECT_NEAR(blobs[0].distance, 0.41, 1e-6);
  EXPECT_NEAR(blobs[0].angle, 0.0, 1e-6);
  EXPECT_EQ(world.leds(1)[0], 255);
  // fb1's controller has no camera: it sees nothing, even of fb0's LEDs.
  world.set_command(0, lit(3, 0, 0, 255));
  world.step();
  EXPECT_TRUE(world.foot_bot_senses(1).camera.empty());
}

TEST(WorldCamera, ADeadRobotsLedsGoOff) {
  World world(arena({foot_bot("fb0", 0, 0, 0, "cam"), foot_bot("fb1", 0.5, 0, 165 * kPi / 180, "plain")}));
  world.set_command(1, lit(0, 0, 255, 0));
  world.step();
  ASSERT_EQ(world.foot_bot_senses(0).camera.size(), 1u);
  world.set_alive(1, false);
  for (std::uint8_t v : world.leds(1)) EXPECT_EQ(v, 0);
  world.step();
  EXPECT_TRUE(world.foot_bot_senses(0).camera.empty());
}

TEST(WorldCamera, ResultsDoNotDependOnTheThreads) {
  auto run = [](int threads) {
    std::vector<scenario::RobotDef> robots;
    for (int i = 0; i < 40; ++i) {
      robots.push_back(foot_bot("fb" + std::to_string(i), (i % 8) * 0.3 - 1, (i / 8) * 0.3 - 1, i * 0.7, "cam"));
    }
    WorldParams params = default_world_params();
    params.threads = threads;
    World world(arena(robots), params);
    for (std::size_t i = 0; i < world.robot_count(); ++i) {
      world.set_command(i, lit(static_cast<int>(i % 12), static_cast<std::uint8_t>(i), 200, 7));
    }
    world.step();
    std::vector<double> out;
    for (std::size_t i = 0; i < world.robot_count(); ++i) {
      for (const Blob& b : world.foot_bot_senses(i).camera) {
        out.push_back(b.distance);
        out.push_back(b.angle);
        out.push_back(b.r);
      }
    }
    return out;
  };
  const std::vector<double> one = run(1);
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one, run(3));
}

TEST(WorldCylinder, AFootBotDrivingIntoACylinderStopsAtIt) {
  scenario::Scenario s = arena({foot_bot("fb0", 0, 0, 0, "plain")});
  s.arena.cylinders = {cylinder("post", 1.0, 0, 0.1)};  // its surface at x = 0.9 on the robot's path
  World world(s);
  FootBotCommandIn forward;
  forward.wheels = {10, 10};  // 0.32 m/s
  world.set_command(0, forward);
  for (int t = 0; t < 60; ++t) world.step();
  const RobotPose p = world.pose(0);
  const double contact = 0.9 - kFootBotRadius;
  EXPECT_LT(p.x, contact + 0.01) << "the body passed into the cylinder";
  EXPECT_GT(p.x, contact - 0.05) << "the robot stopped short of the cylinder";
  // Pressed against it, the front proximity sensors see it.
  EXPECT_GT(world.foot_bot_senses(0).proximity.value[0], 0.5);
  EXPECT_GT(world.foot_bot_senses(0).proximity.value[23], 0.5);
}

TEST(WorldCylinder, ACylinderOccludesRangeAndBearing) {
  auto heard = [](bool with_cylinder) {
    scenario::Scenario s = arena({foot_bot("fb0", 0, 0, 0, "plain"), foot_bot("fb1", 2, 0, 0, "plain")});
    if (with_cylinder) s.arena.cylinders = {cylinder("post", 1.0, 0, 0.1)};
    World world(s);
    world.set_command(0, FootBotCommandIn{});
    world.step();
    for (const RabPacketOut& packet : world.rab_inbox(1)) {
      if (packet.sender == 0) return true;
    }
    return false;
  };
  EXPECT_TRUE(heard(false));
  EXPECT_FALSE(heard(true));
}

TEST(LedLog, WritesOneRowPerChangedLed) {
  const std::string path = ::testing::TempDir() + "/leds_test.csv";
  {
    World world(arena({foot_bot("fb0", 0, 0, 0, "plain"), foot_bot("fb1", 1, 0, 0, "plain")}));
    LedLog log(path);
    log.append(world);  // tick 0, all off: nothing
    world.set_command(1, lit(2, 9, 8, 7));
    world.step();
    log.append(world);  // tick 1: fb1's LED 2
    world.step();
    log.append(world);  // unchanged: nothing
    FootBotCommandIn both = lit(2, 9, 8, 7);
    both.leds[33] = 255;  // LED 11 red
    world.set_command(1, both);
    world.set_command(0, lit(0, 1, 1, 1));
    world.step();
    log.append(world);  // tick 3: fb0's LED 0, fb1's LED 11
    world.set_command(1, FootBotCommandIn{});
    world.step();
    log.append(world);  // tick 4: fb1's LEDs 2 and 11 off
    log.flush();
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "time,tick,robot,led,r,g,b\n"
            "0.100,1,fb1,2,9,8,7\n"
            "0.300,3,fb0,0,1,1,1\n"
            "0.300,3,fb1,11,255,0,0\n"
            "0.400,4,fb1,2,0,0,0\n"
            "0.400,4,fb1,11,0,0,0\n");
  std::remove(path.c_str());
}

TEST(WorldList, ListsEveryCatalogElementWithItsModelParameters) {
  const std::string text = list_known();
  for (const scenario::ElementInfo& e : scenario::scenario_catalog()) {
    EXPECT_NE(text.find("  " + e.name + "  (in " + e.where + ")"), std::string::npos) << e.name;
    for (const scenario::AttributeInfo& a : e.attributes) {
      EXPECT_NE(text.find("    " + a.name + "="), std::string::npos) << e.name << "@" << a.name;
    }
  }
  for (const char* heading : {"robots:\n", "entities:\n", "sensors:\n", "actuators:\n", "media:\n"}) {
    EXPECT_NE(text.find(heading), std::string::npos) << heading;
  }
  // Model parameters come from the world's defaults: change one and the listing follows.
  WorldParams params = default_world_params();
  params.proximity.range = 0.25;
  EXPECT_NE(list_known(params).find("model: range 0.25 m beyond the body"), std::string::npos);
  EXPECT_NE(text.find("model: range 0.1 m beyond the body"), std::string::npos);
  EXPECT_NE(text.find("model: sensor 0 (0.063, 0.0116) m, robot frame"), std::string::npos);
  EXPECT_NE(text.find("colored_blob_omnidirectional_camera"), std::string::npos);
  EXPECT_NE(text.find("range=0.56"), std::string::npos);
}

}  // namespace
}  // namespace swarm::world
