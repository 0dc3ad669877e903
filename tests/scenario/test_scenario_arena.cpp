// Tests of the arena's floor and cylinders and of the per-controller sensor parameters in scenario/scenario.cpp
// (read through parse_scenario), and of the catalog built from the loader's table (scenario/catalog.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "scenario/catalog.hpp"
#include "scenario/scenario.hpp"

namespace swarm::scenario {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kName = "arena.argos";

// A valid scenario with one foot-bot at the origin; `arena` is added to its <arena>, `sensors` to its
// controller's <sensors>.
std::string scenario_text(const std::string& arena, const std::string& sensors = "") {
  return R"(<argos-configuration><framework><experiment length="1" ticks_per_second="10" random_seed="3"/></framework>
  <controllers><spring_damper_line id="sdl"><sensors>)" +
         sensors + R"(</sensors></spring_damper_line></controllers>
  <arena size="6,6,2" center="0,0,0.5">
    <foot-bot id="fb0"><body position="0,0,0"/><controller config="sdl"/></foot-bot>
    )" + arena + R"(
  </arena></argos-configuration>)";
}

Scenario parse(const std::string& arena, const std::string& sensors = "") {
  return parse_scenario(scenario_text(arena, sensors), kName);
}

std::string error_of(const std::string& arena, const std::string& sensors = "") {
  try {
    parse(arena, sensors);
  } catch (const ScenarioError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind(std::string(kName) + ": ", 0), 0u) << message;
    return message;
  }
  ADD_FAILURE() << "no ScenarioError for arena " << arena << " sensors " << sensors;
  return {};
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "'" << (needle) << "' not in: " << (haystack)

// ---------------------------------------------------------------------------------------------------------
// Floor

TEST(ScenarioFloor, DefaultIsAPlainWhiteFloor) {
  const Scenario s = parse("");
  EXPECT_EQ(s.arena.floor.color, (Color{255, 255, 255}));
  EXPECT_TRUE(s.arena.floor.markers.empty());
}

TEST(ScenarioFloor, ReadsMarkersInFileOrderWithNamedAndNumericColours) {
  const Scenario s = parse(R"(<floor id="floor" color="gray50">
      <circle center="1,-1" radius="0.25" color="black"/>
      <rectangle center="0.5,0.5" size="1,0.2" orientation="90" color="10,20,30"/>
      <line from="-2,0" to="2,0" width="0.05" color="white"/>
    </floor>)");
  const FloorDef& floor = s.arena.floor;
  EXPECT_EQ(floor.color, (Color{128, 128, 128}));
  ASSERT_EQ(floor.markers.size(), 3u);
  EXPECT_EQ(floor.markers[0].shape, FloorMarkerDef::Shape::Circle);
  EXPECT_EQ(floor.markers[0].center, Eigen::Vector2d(1, -1));
  EXPECT_DOUBLE_EQ(floor.markers[0].radius, 0.25);
  EXPECT_EQ(floor.markers[0].color, (Color{0, 0, 0}));
  EXPECT_EQ(floor.markers[1].shape, FloorMarkerDef::Shape::Rectangle);
  EXPECT_EQ(floor.markers[1].size, Eigen::Vector2d(1, 0.2));
  EXPECT_DOUBLE_EQ(floor.markers[1].yaw, kPi / 2);
  EXPECT_EQ(floor.markers[1].color, (Color{10, 20, 30}));
  EXPECT_EQ(floor.markers[2].shape, FloorMarkerDef::Shape::Line);
  EXPECT_EQ(floor.markers[2].from, Eigen::Vector2d(-2, 0));
  EXPECT_EQ(floor.markers[2].to, Eigen::Vector2d(2, 0));
  EXPECT_DOUBLE_EQ(floor.markers[2].width, 0.05);
}

TEST(ScenarioFloor, BadFloorsNameTheElementAndWhatIsAllowed) {
  EXPECT_CONTAINS(error_of(R"(<floor><square center="0,0" color="black"/></floor>)"),
                  "/argos-configuration/arena/floor/square: unknown floor marker 'square' in <floor> (one of: circle, "
                  "rectangle, line)");
  EXPECT_CONTAINS(error_of(R"(<floor color="256,0,0"/>)"),
                  "/argos-configuration/arena/floor@color: unknown colour '256,0,0' (a colour name (black, white");
  EXPECT_CONTAINS(error_of(R"(<floor color="pink"/>)"), "floor@color: unknown colour 'pink'");
  EXPECT_CONTAINS(error_of(R"(<floor color="1,2"/>)"), "floor@color: unknown colour '1,2'");
  EXPECT_CONTAINS(error_of(R"(<floor color="1,2,3,4"/>)"), "floor@color: unknown colour '1,2,3,4'");
  EXPECT_CONTAINS(error_of(R"(<floor><circle center="0,0" radius="1"/></floor>)"),
                  "floor/circle@color: missing colour");
  EXPECT_CONTAINS(error_of(R"(<floor><circle center="0,0" radius="0" color="red"/></floor>)"),
                  "floor/circle@radius: '0' is out of range (a number in (0, 10000])");
  EXPECT_CONTAINS(error_of(R"(<floor><circle center="0" radius="1" color="red"/></floor>)"),
                  "floor/circle@center: '0' is not 2 finite numbers (2 comma-separated numbers x,y)");
  EXPECT_CONTAINS(error_of(R"(<floor><circle center="nan,0" radius="1" color="red"/></floor>)"),
                  "floor/circle@center: 'nan,0' is not 2 finite numbers");
  EXPECT_CONTAINS(error_of(R"(<floor><rectangle center="0,0" size="1,-1" color="red"/></floor>)"),
                  "floor/rectangle@size: '1,-1' is out of range (each of x,y a number in (0, 10000] m)");
  EXPECT_CONTAINS(error_of(R"(<floor><line from="1,1" to="1,1" width="0.1" color="red"/></floor>)"),
                  "floor/line@to: a line from '1,1' to itself");
  EXPECT_CONTAINS(error_of(R"(<floor><circle center="0,0" radius="1" color="red" size="2"/></floor>)"),
                  "floor/circle@size: unknown attribute");
  EXPECT_CONTAINS(error_of(R"(<floor source="image"/>)"), "floor@source: floor source 'image' is not supported");
  EXPECT_CONTAINS(error_of(R"(<floor/><floor/>)"), "/argos-configuration/arena/floor[2]: a second <floor>");
}

// ---------------------------------------------------------------------------------------------------------
// Cylinders

TEST(ScenarioCylinder, ReadsAStaticCylinder) {
  const Scenario s = parse(R"(<cylinder id="c1" radius="0.2" height="0.5" movable="false">
      <body position="1,2,0"/></cylinder>)");
  ASSERT_EQ(s.arena.cylinders.size(), 1u);
  EXPECT_EQ(s.arena.cylinders[0].id, "c1");
  EXPECT_DOUBLE_EQ(s.arena.cylinders[0].radius, 0.2);
  EXPECT_DOUBLE_EQ(s.arena.cylinders[0].height, 0.5);
  EXPECT_EQ(s.arena.cylinders[0].position, Eigen::Vector3d(1, 2, 0));
}

TEST(ScenarioCylinder, BadCylindersAreRefused) {
  EXPECT_CONTAINS(error_of(R"(<cylinder id="c1" radius="0" height="0.5"><body position="1,1,0"/></cylinder>)"),
                  "/argos-configuration/arena/cylinder@radius: '0' is out of range (a number in (0, 10000])");
  EXPECT_CONTAINS(error_of(R"(<cylinder id="c1" radius="0.1"><body position="1,1,0"/></cylinder>)"),
                  "cylinder@height: missing required attribute 'height'");
  EXPECT_CONTAINS(error_of(R"(<cylinder id="c1" radius="0.1" height="1" movable="true"><body position="1,1,0"/></cylinder>)"),
                  "cylinder@movable: movable cylinders are not supported");
  EXPECT_CONTAINS(error_of(R"(<cylinder id="c1" radius="0.1" height="1"/>)"),
                  "cylinder/body: missing required element <body>");
  EXPECT_CONTAINS(error_of(R"(<cylinder id="c1" radius="0.1" height="1"><body position="1,1,0" orientation="0,10,0"/></cylinder>)"),
                  "a cylinder cannot be pitched or rolled");
  EXPECT_CONTAINS(error_of(R"(<box id="x" size="0.1,0.1,0.1"><body position="2,2,0"/></box>
                             <cylinder id="x" radius="0.1" height="1"><body position="1,1,0"/></cylinder>)"),
                  "duplicate entity id 'x'");
}

TEST(ScenarioCylinder, RobotsMustBeClearOfCylinders) {
  // fb0 stands at the origin: a cylinder of radius 0.1 centred 0.18 m away overlaps its 0.085 m body.
  EXPECT_CONTAINS(error_of(R"(<cylinder id="post" radius="0.1" height="1"><body position="0.18,0,0"/></cylinder>)"),
                  "foot-bot 'fb0' at (0, 0, 0) overlaps cylinder 'post'");
  // 0.19 m away it only touches: 0.1 + 0.085 < 0.19.
  EXPECT_NO_THROW(parse(R"(<cylinder id="post" radius="0.1" height="1"><body position="0.19,0,0"/></cylinder>)"));
}

TEST(ScenarioCylinder, DistributeDrawsAroundCylinders) {
  // A cylinder of radius 1.2 at (1.5, 1.5) covers much of the arena; every robot drawn must land clear of it.
  const Scenario s = parse(R"(<cylinder id="big" radius="1.2" height="1"><body position="1.5,1.5,0"/></cylinder>
      <distribute><position method="uniform" min="-2.9,-2.9,0" max="2.9,2.9,0"/>
        <orientation method="constant" values="0,0,0"/>
        <entity quantity="20" max_trials="1000"><foot-bot id="d"><controller config="sdl"/></foot-bot></entity>
      </distribute>)");
  ASSERT_EQ(s.robots.size(), 21u);
  for (const RobotDef& robot : s.robots) {
    EXPECT_GE((robot.position - Eigen::Vector3d(1.5, 1.5, 0)).norm(), 1.2 + 0.085) << robot.id;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Per-controller sensor parameters

TEST(ScenarioSensors, GroundNoiseAndCameraAreReadFromTheControllersSensors) {
  const Scenario plain = parse("");
  EXPECT_EQ(plain.controllers[0].ground.noise_level, GroundSensorDef{}.noise_level);
  EXPECT_FALSE(plain.controllers[0].camera.enabled);

  const Scenario s = parse("", R"(<footbot_motor_ground implementation="rot_z_only" noise_level="0.05"/>
      <colored_blob_omnidirectional_camera implementation="rot_z_only" medium="leds" range="0.8"
                                           check_occlusions="false"/>)");
  const ControllerDef& c = s.controllers[0];
  EXPECT_DOUBLE_EQ(c.ground.noise_level, 0.05);
  EXPECT_TRUE(c.camera.enabled);
  EXPECT_DOUBLE_EQ(c.camera.range, 0.8);
  EXPECT_FALSE(c.camera.check_occlusions);

  const Scenario listed = parse("", "<colored_blob_omnidirectional_camera/>");
  EXPECT_TRUE(listed.controllers[0].camera.enabled);
  EXPECT_DOUBLE_EQ(listed.controllers[0].camera.range, OmnidirectionalCameraDef{}.range);
  EXPECT_TRUE(listed.controllers[0].camera.check_occlusions);
}

TEST(ScenarioSensors, BadSensorParametersAreRefused) {
  EXPECT_CONTAINS(error_of("", R"(<footbot_motor_ground noise_level="1.5"/>)"),
                  "/argos-configuration/controllers/spring_damper_line/sensors/footbot_motor_ground@noise_level: '1.5' "
                  "is out of range (a number in [0, 1])");
  EXPECT_CONTAINS(error_of("", R"(<colored_blob_omnidirectional_camera range="0"/>)"),
                  "colored_blob_omnidirectional_camera@range: '0' is out of range (a number in (0, 10])");
  EXPECT_CONTAINS(error_of("", R"(<colored_blob_omnidirectional_camera check_occlusions="maybe"/>)"),
                  "colored_blob_omnidirectional_camera@check_occlusions: 'maybe' is not a boolean");
  EXPECT_CONTAINS(error_of("", R"(<colored_blob_omnidirectional_camera aperture="70"/>)"),
                  "colored_blob_omnidirectional_camera@aperture: unknown attribute");
}

// ---------------------------------------------------------------------------------------------------------
// Catalog

TEST(ScenarioCatalog, ListsEveryKnownElementWithTheLoadersDefaults) {
  std::set<std::string> names;
  for (const ElementInfo& e : scenario_catalog()) names.insert(e.category + ":" + e.name);
  for (const char* expected :
       {"robot:foot-bot", "robot:eye-bot", "entity:box", "entity:cylinder", "entity:floor", "entity:distribute",
        "sensor:positioning", "sensor:footbot_proximity", "sensor:range_and_bearing", "sensor:footbot_motor_ground",
        "sensor:eyebot_altitude", "sensor:colored_blob_omnidirectional_camera", "actuator:differential_steering",
        "actuator:range_and_bearing", "actuator:leds", "actuator:quadrotor_position", "actuator:quadrotor_speed",
        "medium:range_and_bearing"}) {
    EXPECT_EQ(names.count(expected), 1u) << expected;
  }
  auto attribute = [](const std::string& element, const std::string& name) {
    for (const ElementInfo& e : scenario_catalog()) {
      if (e.name != element) continue;
      for (const AttributeInfo& a : e.attributes) {
        if (a.name == name) return a;
      }
    }
    ADD_FAILURE() << element << "@" << name << " not listed";
    return AttributeInfo{};
  };
  EXPECT_EQ(attribute("colored_blob_omnidirectional_camera", "range").default_value, "0.56");
  EXPECT_EQ(attribute("colored_blob_omnidirectional_camera", "range").allowed, "a number in (0, 10] m");
  EXPECT_EQ(attribute("footbot_motor_ground", "noise_level").default_value, "0");
  EXPECT_EQ(attribute("floor", "color").default_value, "white");
  EXPECT_EQ(attribute("foot-bot", "rab_range").default_value, "3");
  EXPECT_EQ(attribute("cylinder", "radius").default_value, "");  // required
}

// Every device the catalog lists is one the loader accepts in a controller.
TEST(ScenarioCatalog, EveryListedDeviceLoads) {
  for (const ElementInfo& e : scenario_catalog()) {
    if (e.category != "sensor" && e.category != "actuator") continue;
    const std::string text = R"(<argos-configuration><framework><experiment ticks_per_second="10"/></framework>
      <controllers><sdl_like id="c"><)" + e.category + "s><" + e.name + "/></" + e.category +
                             R"(s></sdl_like></controllers><arena size="2,2,1">
      <foot-bot id="fb0"><body position="0,0,0"/><controller config="c"/></foot-bot></arena></argos-configuration>)";
    EXPECT_NO_THROW(parse_scenario(text, kName)) << e.name;
  }
}

}  // namespace
}  // namespace swarm::scenario
