// Tests of scenario/scenario.cpp through its public face: the thesis file, defaults, distribute, and every kind
// of bad input, each of which must be one ScenarioError line naming the file, the element path and the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <set>
#include <string>

#include "scenario/scenario.hpp"

namespace swarm::scenario {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kThesis = std::string(SWARM_SOURCE_DIR) + "/experiments/thesis.argos";
constexpr const char* kName = "test.argos";

// A small valid scenario; each test replaces the part it is about.
struct Xml {
  std::string framework = R"(<experiment length="10" ticks_per_second="10" random_seed="1"/>)";
  std::string controllers =
      R"(<spring_damper_line id="sdl"><params k="7" c="1"/></spring_damper_line><eye_bot_circle id="ebc"/>)";
  std::string arena_attributes = R"(size="4,4,2" center="0,0,0.5")";
  std::string arena = R"(<foot-bot id="fb0"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  std::string tail;  // physics_engines, media, cosimulation, visualization...

  std::string str() const {
    return "<?xml version=\"1.0\" ?>\n<argos-configuration>\n  <framework>" + framework +
           "</framework>\n  <controllers>" + controllers + "</controllers>\n  <arena " + arena_attributes + ">\n" +
           arena + "\n  </arena>\n" + tail + "\n</argos-configuration>\n";
  }
};

Scenario parse(const Xml& xml, const LoadOptions& options = {}) {
  return parse_scenario(xml.str(), kName, options);
}

// The message of the ScenarioError `text` raises; fails the test if there is none, or if it is not one line
// starting with the file name.
std::string error_of(const std::string& text, const std::string& name = kName) {
  try {
    parse_scenario(text, name);
  } catch (const ScenarioError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.find('\r'), std::string::npos) << message;
    EXPECT_EQ(message.rfind(name + ": ", 0), 0u) << message;
    return message;
  }
  ADD_FAILURE() << "no ScenarioError for:\n" << text;
  return {};
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "'" << (needle) << "' not in: " << (haystack)

void expect_error(const Xml& xml, std::initializer_list<const char*> parts) {
  const std::string message = error_of(xml.str());
  for (const char* part : parts) EXPECT_CONTAINS(message, part);
}

Xml with_experiment(const std::string& attributes) {
  Xml xml;
  xml.framework = "<experiment " + attributes + "/>";
  return xml;
}

// ---------------------------------------------------------------------------------------------------------
// The thesis scenario

TEST(ScenarioThesis, LoadsTheSeedThesisSwarm) {
  const Scenario s = load_scenario(kThesis);
  EXPECT_EQ(s.file, kThesis);
  EXPECT_DOUBLE_EQ(s.experiment.length, 60.0);
  EXPECT_EQ(s.experiment.ticks_per_second, 10);
  EXPECT_EQ(s.experiment.random_seed, 124u);

  ASSERT_EQ(s.robots.size(), 8u);
  const char* ids[] = {"fb0", "fb1", "fb2", "fb3", "eb0", "eb1", "eb2", "eb3"};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(s.robots[i].id, ids[i]);

  const Eigen::Vector3d eye_bot_starts[] = {{0.5, 0, 0}, {-0.5, 0, 0}, {0, 0.5, 0}, {0, -0.5, 0}};
  for (std::size_t i = 0; i < 4; ++i) {
    const RobotDef& eye_bot = s.robots[4 + i];
    EXPECT_EQ(eye_bot.kind, RobotKind::EyeBot);
    EXPECT_EQ(eye_bot.position, eye_bot_starts[i]) << eye_bot.id;
    EXPECT_EQ(eye_bot.yaw, 0.0);
    EXPECT_EQ(eye_bot.controller, "ebc");
    EXPECT_EQ(eye_bot.rab_range, 5.0);
  }

  for (std::size_t i = 0; i < 4; ++i) {
    const RobotDef& foot_bot = s.robots[i];
    EXPECT_EQ(foot_bot.kind, RobotKind::FootBot);
    EXPECT_EQ(foot_bot.controller, "sdl");
    EXPECT_EQ(foot_bot.rab_range, 3.0);
    EXPECT_EQ(foot_bot.position.z(), 0.0);
    EXPECT_GE(foot_bot.position.x(), -2.5);
    EXPECT_LE(foot_bot.position.x(), 2.5);
    EXPECT_GE(foot_bot.position.y(), -2.5);
    EXPECT_LE(foot_bot.position.y(), 2.5);
    EXPECT_GE(foot_bot.yaw, -kPi);
    EXPECT_LE(foot_bot.yaw, kPi);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_GE((foot_bot.position - s.robots[j].position).norm(), 2 * 0.085)
          << foot_bot.id << " overlaps " << s.robots[j].id;
    }
  }

  ASSERT_EQ(s.controllers.size(), 2u);
  const ControllerDef* line = s.find_controller("sdl");
  ASSERT_NE(line, nullptr);
  EXPECT_EQ(line->name, "spring_damper_line");
  const std::map<std::string, std::string> line_params{{"k", "7"}, {"c", "1"}, {"lambda", "4"}, {"d0", "1"}};
  EXPECT_EQ(line->params, line_params);
  EXPECT_EQ(line->sensors, (std::vector<std::string>{"positioning", "footbot_proximity", "range_and_bearing"}));
  EXPECT_EQ(line->actuators, (std::vector<std::string>{"differential_steering", "range_and_bearing"}));
  const ControllerDef* circle = s.find_controller("ebc");
  ASSERT_NE(circle, nullptr);
  EXPECT_EQ(circle->name, "eye_bot_circle");
  const std::map<std::string, std::string> circle_params{
      {"altitude", "3.0"}, {"radius", "1.5"}, {"orbit_speed", "0.3"}};  // verbatim: "3.0" stays "3.0"
  EXPECT_EQ(circle->params, circle_params);
  EXPECT_EQ(circle->sensors, (std::vector<std::string>{"positioning", "range_and_bearing", "eyebot_altitude"}));
  EXPECT_EQ(circle->actuators, (std::vector<std::string>{"quadrotor_position", "range_and_bearing"}));

  EXPECT_EQ(s.arena.size, Eigen::Vector3d(8, 8, 4));
  EXPECT_EQ(s.arena.center, Eigen::Vector3d(0, 0, 2));
  ASSERT_EQ(s.arena.boxes.size(), 4u);
  std::set<std::string> walls;
  for (const BoxDef& box : s.arena.boxes) {
    walls.insert(box.id);
    EXPECT_DOUBLE_EQ(box.size.z(), 0.5);
    EXPECT_DOUBLE_EQ(std::min(box.size.x(), box.size.y()), 0.1);
    EXPECT_DOUBLE_EQ(std::max(box.size.x(), box.size.y()), 8.0);
    // Inside the arena, against its border.
    const double reach_x = std::abs(box.position.x()) + box.size.x() / 2;
    const double reach_y = std::abs(box.position.y()) + box.size.y() / 2;
    EXPECT_LE(reach_x, 4.0 + 1e-12) << box.id;
    EXPECT_LE(reach_y, 4.0 + 1e-12) << box.id;
    EXPECT_NEAR(std::min(reach_x, reach_y), 4.0, 1e-12) << box.id;
  }
  EXPECT_EQ(walls, (std::set<std::string>{"wall_north", "wall_south", "wall_east", "wall_west"}));

  EXPECT_EQ(s.physics.iterations, 10);
  EXPECT_TRUE(s.rab.present);
  EXPECT_EQ(s.rab.id, "rab");
  EXPECT_TRUE(s.rab.check_occlusions);
  EXPECT_EQ(s.rab.noise_std_dev, 0.0);
  EXPECT_EQ(s.rab.packet_drop_prob, 0.0);
  EXPECT_EQ(s.cosim.mode, TimeMode::Lockstep);
  EXPECT_EQ(s.cosim.tick_deadline, 1.0);
  EXPECT_EQ(s.cosim.liveliness_timeout, 1.0);
  EXPECT_EQ(s.cosim.log_every, 1);
}

TEST(ScenarioThesis, SameSeedSamePlacementsOtherSeedOthers) {
  const Scenario first = load_scenario(kThesis);
  const Scenario again = load_scenario(kThesis);
  LoadOptions other_seed;
  other_seed.seed = 125;
  const Scenario other = load_scenario(kThesis, other_seed);
  EXPECT_EQ(other.experiment.random_seed, 125u);  // the seed in use, for summary.json

  ASSERT_EQ(first.robots.size(), again.robots.size());
  ASSERT_EQ(first.robots.size(), other.robots.size());
  int moved = 0;
  for (std::size_t i = 0; i < first.robots.size(); ++i) {
    EXPECT_EQ(first.robots[i].position, again.robots[i].position) << first.robots[i].id;
    EXPECT_EQ(first.robots[i].yaw, again.robots[i].yaw) << first.robots[i].id;
    EXPECT_EQ(first.robots[i].id, other.robots[i].id);
    if (first.robots[i].position != other.robots[i].position) ++moved;
  }
  EXPECT_EQ(moved, 4);  // every foot-bot, no eye-bot

  LoadOptions same_seed;
  same_seed.seed = 124;
  const Scenario overridden = load_scenario(kThesis, same_seed);
  for (std::size_t i = 0; i < first.robots.size(); ++i) {
    EXPECT_EQ(first.robots[i].position, overridden.robots[i].position);
  }
}

// Pins the placement algorithm (mt19937_64, 53-bit uniforms, position then orientation per draw): any change
// to it moves every experiment's start poses, which must be a deliberate decision.
TEST(ScenarioThesis, FootBotStartPosesForSeed124ArePinned) {
  const Scenario s = load_scenario(kThesis);
  struct Pose {
    const char* id;
    double x, y, yaw;
  };
  const Pose expected[] = {
      {"fb0", 1.5625656798280536, -2.1467290862815345, 0.69892557699535862},
      {"fb1", 0.20495726131081415, -1.9796069903379947, 0.29377975844958887},
      {"fb2", -2.2517639410767751, -2.1382669633224687, -1.9499383014179139},
      {"fb3", 1.5424960553154907, -1.6526760748815721, -2.3738266679594959},
  };
  for (std::size_t i = 0; i < 4; ++i) {
    const RobotDef& robot = s.robots[i];
    std::printf("%s x=%.17g y=%.17g yaw=%.17g rad\n", robot.id.c_str(), robot.position.x(), robot.position.y(),
                robot.yaw);  // for the record: the thesis' start poses
    EXPECT_EQ(robot.id, expected[i].id);
    EXPECT_NEAR(robot.position.x(), expected[i].x, 1e-12);
    EXPECT_NEAR(robot.position.y(), expected[i].y, 1e-12);
    EXPECT_NEAR(robot.yaw, expected[i].yaw, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------------------
// Valid inputs

TEST(ScenarioLoader, OptionalSectionsTakeTheStructDefaults) {
  Xml xml;
  xml.framework = "<experiment/>";
  const Scenario s = parse(xml);
  EXPECT_EQ(s.file, kName);
  const ExperimentDef experiment_defaults;
  EXPECT_EQ(s.experiment.length, experiment_defaults.length);
  EXPECT_EQ(s.experiment.ticks_per_second, experiment_defaults.ticks_per_second);
  EXPECT_EQ(s.experiment.random_seed, experiment_defaults.random_seed);
  const RabMediumDef rab_defaults;
  EXPECT_FALSE(s.rab.present);
  EXPECT_EQ(s.rab.check_occlusions, rab_defaults.check_occlusions);
  EXPECT_EQ(s.physics.iterations, PhysicsDef{}.iterations);
  const CosimDef cosim_defaults;
  EXPECT_EQ(s.cosim.mode, cosim_defaults.mode);
  EXPECT_EQ(s.cosim.tick_deadline, cosim_defaults.tick_deadline);
  EXPECT_EQ(s.cosim.liveliness_timeout, cosim_defaults.liveliness_timeout);
  EXPECT_EQ(s.cosim.reading_spread, 0.0);
  EXPECT_EQ(s.cosim.log_every, cosim_defaults.log_every);
  ASSERT_EQ(s.robots.size(), 1u);
  EXPECT_EQ(s.robots[0].rab_range, RobotDef{}.rab_range);
  EXPECT_TRUE(s.arena.boxes.empty());
}

TEST(ScenarioLoader, ReadsEverySectionAndConvertsDegrees) {
  Xml xml;
  xml.framework =
      R"(<system threads="4"/><experiment length="0" ticks_per_second="1000" random_seed="18446744073709551615"/>)";
  xml.controllers = R"(<spring_damper_line id="sdl" library="build/libsdl.so"><sensors><positioning
      implementation="default"/></sensors><actuators><leds implementation="default"/></actuators>
      <params k=" 15 " c="1.5e0"/></spring_damper_line>)";
  xml.arena = R"(
    <box id="b" size="0.5,0.5,0.5" movable="false"><body position="1,1,0" orientation="45,0,0"/></box>
    <foot-bot id="a_1" rab_range="100"><body position="-1,-1,0" orientation="90,0,0"/><controller config="sdl"/></foot-bot>
    <eye-bot id="E"><body position="1,-1,1.5" orientation="450,0,0"/><controller config="sdl"/></eye-bot>
    <foot-bot id="c"><body position="+1.5,-1,0" orientation="-270,0,0"/><controller config="sdl"/></foot-bot>)";
  xml.tail = R"(<physics_engines><dynamics2d id="d" iterations="100"/><pointmass3d id="p"/></physics_engines>
    <media><range_and_bearing id="rab2" check_occlusions="false" noise_std_dev="1" packet_drop_prob="0.25"/></media>
    <visualization><qt-opengl><camera><placement idx="0" position="0,0,1"/></camera></qt-opengl></visualization>
    <cosimulation><time mode="realtime" tick_deadline="60" liveliness_timeout="0.5" reading_spread="0.9"/>
    <output log_every="100000"/>
    </cosimulation>)";
  const Scenario s = parse(xml);
  EXPECT_EQ(s.experiment.length, 0.0);
  EXPECT_EQ(s.experiment.ticks_per_second, 1000);
  EXPECT_EQ(s.experiment.random_seed, 18446744073709551615u);
  ASSERT_EQ(s.controllers.size(), 1u);
  EXPECT_EQ(s.controllers[0].params.at("k"), " 15 ");  // verbatim: the registry validates values
  EXPECT_EQ(s.controllers[0].params.at("c"), "1.5e0");
  EXPECT_EQ(s.controllers[0].sensors, std::vector<std::string>{"positioning"});
  EXPECT_EQ(s.controllers[0].actuators, std::vector<std::string>{"leds"});
  ASSERT_EQ(s.arena.boxes.size(), 1u);
  EXPECT_NEAR(s.arena.boxes[0].yaw, kPi / 4, 1e-15);
  ASSERT_EQ(s.robots.size(), 3u);
  EXPECT_EQ(s.robots[0].id, "a_1");
  EXPECT_NEAR(s.robots[0].yaw, kPi / 2, 1e-15);
  EXPECT_EQ(s.robots[0].rab_range, 100.0);
  EXPECT_EQ(s.robots[1].kind, RobotKind::EyeBot);
  EXPECT_EQ(s.robots[1].position, Eigen::Vector3d(1, -1, 1.5));
  EXPECT_NEAR(s.robots[1].yaw, kPi / 2, 1e-15);  // 450 degrees
  EXPECT_NEAR(s.robots[2].yaw, kPi / 2, 1e-15);  // -270 degrees
  EXPECT_EQ(s.robots[2].position.x(), 1.5);
  EXPECT_EQ(s.physics.iterations, 100);
  EXPECT_TRUE(s.rab.present);
  EXPECT_EQ(s.rab.id, "rab2");
  EXPECT_FALSE(s.rab.check_occlusions);
  EXPECT_EQ(s.rab.noise_std_dev, 1.0);
  EXPECT_EQ(s.rab.packet_drop_prob, 0.25);
  EXPECT_EQ(s.cosim.mode, TimeMode::Realtime);
  EXPECT_EQ(s.cosim.tick_deadline, 60.0);
  EXPECT_EQ(s.cosim.liveliness_timeout, 0.5);
  EXPECT_EQ(s.cosim.reading_spread, 0.9);
  EXPECT_EQ(s.cosim.log_every, 100000);
  EXPECT_EQ(s.find_robot("E"), &s.robots[1]);
  EXPECT_EQ(s.find_robot("e"), nullptr);
  EXPECT_EQ(s.find_controller("nope"), nullptr);
}

TEST(ScenarioLoader, SeedZeroIsAnOrdinaryReproducibleSeed) {
  Xml xml;
  xml.framework = R"(<experiment random_seed="0"/>)";
  xml.arena = R"(<distribute><position method="uniform" min="-1,-1,0" max="1,1,0"/>
      <orientation method="uniform" min="0,0,0" max="360,0,0"/>
      <entity quantity="3"><foot-bot id="r"><controller config="sdl"/></foot-bot></entity></distribute>)";
  const Scenario a = parse(xml);
  const Scenario b = parse(xml);
  EXPECT_EQ(a.experiment.random_seed, 0u);
  ASSERT_EQ(a.robots.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(a.robots[i].position, b.robots[i].position);
}

TEST(ScenarioLoader, DistributeKeepsFileOrderAndAvoidsFixedRobotsDefinedLater) {
  Xml xml;
  xml.arena_attributes = R"(size="1,1,2" center="0,0,0.5")";
  // Room for very few foot-bots; the fixed one at the centre comes after the distribute in the file but is
  // placed first, so the generated ones must avoid it.
  xml.arena = R"(
    <foot-bot id="first"><body position="-0.3,-0.3,0"/><controller config="sdl"/></foot-bot>
    <distribute><position method="gaussian" mean="0,0,0" std_dev="0.3,0.3,0"/>
      <orientation method="constant" values="30,0,0"/>
      <entity quantity="5" max_trials="1000" base_num="7"><foot-bot id="g" rab_range="2"><controller config="sdl"/></foot-bot></entity>
    </distribute>
    <foot-bot id="centre"><body position="0,0,0"/><controller config="sdl"/></foot-bot>
    <distribute><position method="constant" values="0,0,1"/><orientation method="gaussian" mean="0,0,0" std_dev="90,0,0"/>
      <entity quantity="1"><eye-bot id="air"><controller config="ebc"/></eye-bot></entity></distribute>)";
  const Scenario s = parse(xml);
  const char* ids[] = {"first", "g7", "g8", "g9", "g10", "g11", "centre", "air0"};
  ASSERT_EQ(s.robots.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(s.robots[i].id, ids[i]);
  for (std::size_t i = 1; i <= 5; ++i) {
    EXPECT_NEAR(s.robots[i].yaw, kPi / 6, 1e-15);
    EXPECT_EQ(s.robots[i].rab_range, 2.0);
    EXPECT_LE(std::abs(s.robots[i].position.x()) + 0.085, 0.5);
    EXPECT_LE(std::abs(s.robots[i].position.y()) + 0.085, 0.5);
  }
  for (std::size_t i = 0; i < 7; ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_GE((s.robots[i].position - s.robots[j].position).norm(), 0.17) << s.robots[i].id << s.robots[j].id;
    }
  }
  // The eye-bot is in the air layer: it may hover over the foot-bot at the centre.
  EXPECT_EQ(s.robots[7].kind, RobotKind::EyeBot);
  EXPECT_EQ(s.robots[7].position, Eigen::Vector3d(0, 0, 1));
}

TEST(ScenarioLoader, TouchingBodiesAreNotOverlapping) {
  Xml xml;
  xml.arena_attributes = R"(size="0.34,0.17,1")";
  xml.arena = R"(<foot-bot id="a"><body position="-0.085,0,0"/><controller config="sdl"/></foot-bot>
      <foot-bot id="b"><body position="0.085,0,0"/><controller config="sdl"/></foot-bot>)";
  EXPECT_EQ(parse(xml).robots.size(), 2u);
}

TEST(ScenarioLoader, ManyRobotsPlaceQuickly) {
  Xml xml;
  xml.arena_attributes = R"(size="40,40,2")";
  xml.arena = R"(<distribute><position method="uniform" min="-20,-20,0" max="20,20,0"/>
      <orientation method="uniform" min="0,0,0" max="360,0,0"/>
      <entity quantity="5000" max_trials="100"><foot-bot id="f"><controller config="sdl"/></foot-bot></entity>
    </distribute>)";
  const Scenario s = parse(xml);
  ASSERT_EQ(s.robots.size(), 5000u);
  EXPECT_EQ(s.robots.back().id, "f4999");
}

TEST(ScenarioLoader, NamesRoundTrip) {
  EXPECT_STREQ(to_string(RobotKind::FootBot), "foot-bot");
  EXPECT_STREQ(to_string(RobotKind::EyeBot), "eye-bot");
  EXPECT_STREQ(to_string(TimeMode::Lockstep), "lockstep");
  EXPECT_STREQ(to_string(TimeMode::Realtime), "realtime");
  for (RobotKind kind : {RobotKind::FootBot, RobotKind::EyeBot})
    EXPECT_EQ(robot_kind_from_string(to_string(kind)), kind);
  for (TimeMode mode : {TimeMode::Lockstep, TimeMode::Realtime})
    EXPECT_EQ(time_mode_from_string(to_string(mode)), mode);
  EXPECT_EQ(robot_kind_from_string("kilobot"), std::nullopt);
  EXPECT_EQ(robot_kind_from_string("Foot-Bot"), std::nullopt);
  EXPECT_EQ(time_mode_from_string("fast"), std::nullopt);
}

// ---------------------------------------------------------------------------------------------------------
// Files and XML

TEST(ScenarioErrors, MissingFile) {
  const std::string path = "/nonexistent-dir/missing.argos";
  try {
    load_scenario(path);
    FAIL() << "loaded a missing file";
  } catch (const ScenarioError& error) {
    EXPECT_STREQ(error.what(), "/nonexistent-dir/missing.argos: /: cannot open (No such file or directory)");
  }
}

TEST(ScenarioErrors, DirectoryIsNotAScenario) {
  const std::string path = std::string(SWARM_SOURCE_DIR) + "/experiments";
  try {
    load_scenario(path);
    FAIL() << "loaded a directory";
  } catch (const ScenarioError& error) {
    EXPECT_EQ(std::string(error.what()), path + ": /: cannot open (not a regular file)");
  }
}

TEST(ScenarioErrors, MalformedXmlGivesTheLine) {
  const std::string message =
      error_of("<?xml version=\"1.0\" ?>\n<argos-configuration>\n  <framework>\n</argos-configuration>\n");
  // tinyxml2 reports the line of the element left open.
  EXPECT_EQ(message,
            "test.argos: line 3: malformed XML: XML_ERROR_MISMATCHED_ELEMENT: XMLElement name=framework "
            "(well-formed XML)");
  EXPECT_CONTAINS(error_of("<argos-configuration>\n\n<framework a=1/>\n</argos-configuration>"),
                  "test.argos: line 3: malformed XML: XML_ERROR_PARSING_ATTRIBUTE");
}

TEST(ScenarioErrors, EmptyAndBinaryInput) {
  EXPECT_CONTAINS(error_of(""), "malformed XML");
  EXPECT_CONTAINS(error_of(std::string("<argos-configuration>\0</argos-configuration>", 45)),
                  "test.argos: byte 21: NUL character in the file (a text XML file)");
}

TEST(ScenarioErrors, WrongRoot) {
  EXPECT_EQ(error_of("<argos><framework/></argos>"),
            "test.argos: /argos: wrong root element 'argos' (<argos-configuration>)");
  EXPECT_CONTAINS(error_of("<argos-configuration/><argos-configuration/>"),
                  "test.argos: /argos-configuration[2]: a second root element");
}

TEST(ScenarioErrors, DeepNestingFailsCleanly) {
  std::string deep = "<argos-configuration><visualization>";
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  for (int i = 0; i < 100000; ++i) deep += "</a>";
  deep += "</visualization></argos-configuration>";
  const std::string message = error_of(deep);
  EXPECT_CONTAINS(message, "test.argos: line 1: malformed XML: ");
  EXPECT_CONTAINS(message, "XML_ELEMENT_DEPTH_EXCEEDED");
}

TEST(ScenarioErrors, HugeInputIsRefusedBeforeParsing) {
  const std::string huge = "<argos-configuration>" + std::string(17u << 20, ' ') + "</argos-configuration>";
  EXPECT_EQ(error_of(huge),
            "test.argos: /: file too large: " + std::to_string(huge.size()) + " bytes (at most 16777216 bytes)");
}

TEST(ScenarioErrors, HugeFileIsRefused) {
  const std::string path = ::testing::TempDir() + "swarm_huge_scenario.argos";
  {
    std::ofstream out(path, std::ios::binary);
    out << "<argos-configuration>" << std::string(17u << 20, ' ') << "</argos-configuration>";
  }
  try {
    load_scenario(path);
    ADD_FAILURE() << "loaded a 17 MiB file";
  } catch (const ScenarioError& error) {
    EXPECT_CONTAINS(error.what(), path + ": /: file too large");
  }
  std::remove(path.c_str());
}

// ---------------------------------------------------------------------------------------------------------
// Structure: sections, elements, attributes

TEST(ScenarioErrors, MissingRequiredSection) {
  const std::string message = error_of(
      "<argos-configuration><framework><experiment/></framework><controllers><a id=\"a\"/></controllers>"
      "</argos-configuration>");
  EXPECT_EQ(message,
            "test.argos: /argos-configuration/arena: missing required element <arena> "
            "(exactly one per <argos-configuration>)");
  EXPECT_CONTAINS(error_of("<argos-configuration/>"), "/argos-configuration/framework: missing required element");
  Xml xml;
  xml.framework = "<system threads=\"1\"/>";
  expect_error(xml, {"/argos-configuration/framework/experiment: missing required element <experiment>"});
}

TEST(ScenarioErrors, DuplicateSection) {
  Xml xml;
  xml.tail = "<media/><media/>";
  expect_error(xml, {"/argos-configuration/media[2]: duplicate element <media> (at most one per "
                     "<argos-configuration>)"});
}

TEST(ScenarioErrors, MissingRequiredAttribute) {
  Xml xml;
  xml.arena = R"(<box id="b"><body position="1,1,0"/></box>)";
  expect_error(xml, {"test.argos: /argos-configuration/arena/box@size: missing required attribute 'size' "
                     "(3 comma-separated numbers x,y,z)"});
  xml.arena = R"(<foot-bot><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot@id: missing required attribute 'id'", "[A-Za-z0-9_]{1,15}"});
  xml.arena = R"(<foot-bot id="f"><body/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot/body@position: missing required attribute 'position'"});
  xml.arena = R"(<foot-bot id="f"><body position="0,0,0"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot/controller: missing required element <controller>"});
  xml.arena = R"(<foot-bot id="f"><body position="0,0,0"/><controller/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot/controller@config: missing required attribute 'config'"});
  xml.arena_attributes = R"(center="0,0,0")";
  expect_error(xml, {"/argos-configuration/arena@size: missing required attribute 'size'"});
}

TEST(ScenarioErrors, UnknownElement) {
  Xml xml;
  xml.framework = R"(<experiment/><profiling/>)";
  expect_error(xml, {"test.argos: /argos-configuration/framework/profiling: unknown element 'profiling' in "
                     "<framework> (one of: system, experiment)"});
  xml = Xml{};
  xml.tail = "<loop_functions label=\"x\"/>";
  expect_error(xml, {"/argos-configuration/loop_functions: unknown element 'loop_functions'",
                     "(one of: framework, controllers, arena, physics_engines, media, visualization, cosimulation)"});
  xml = Xml{};
  xml.tail = "<media><led id=\"leds\"/></media>";
  expect_error(xml, {"/argos-configuration/media/led: unknown element 'led' in <media> (one of: range_and_bearing)"});
  xml = Xml{};
  xml.tail = "<cosimulation><outage/></cosimulation>";
  expect_error(xml, {"/argos-configuration/cosimulation/outage: unknown element 'outage'",
                     "(one of: time, output, faults, network)"});
  xml = Xml{};
  xml.arena = R"(<foot-bot id="f"><body position="0,0,0"/><controller config="sdl"/><leds/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot/leds: unknown element 'leds' in <foot-bot> "
                     "(one of: body, controller)"});
}

TEST(ScenarioErrors, UnknownAttribute) {
  expect_error(with_experiment(R"(lenght="60")"),
               {"test.argos: /argos-configuration/framework/experiment@lenght: unknown attribute 'lenght' "
                "(one of: length, ticks_per_second, random_seed)"});
  Xml xml;
  xml.arena = R"(<foot-bot id="f" rab_data_size="10"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot@rab_data_size: unknown attribute 'rab_data_size' "
                     "(one of: id, rab_range)"});
  xml = Xml{};
  xml.tail = R"(<physics_engines><pointmass3d id="p" iterations="3"/></physics_engines>)";
  expect_error(xml, {"/argos-configuration/physics_engines/pointmass3d@iterations: unknown attribute", "(one of: id)"});
  xml = Xml{};
  xml.tail = R"(<media id="m"/>)";
  expect_error(xml, {"/argos-configuration/media@id: unknown attribute 'id' (<media> takes no attributes)"});
}

// ---------------------------------------------------------------------------------------------------------
// Numbers

struct BadNumber {
  const char* attributes;  // on <experiment>
  const char* path;
  const char* problem;
  const char* allowed;
};

class ScenarioBadNumbers : public ::testing::TestWithParam<BadNumber> {};

TEST_P(ScenarioBadNumbers, AreOneLineErrorsWithTheRange) {
  const BadNumber& bad = GetParam();
  const std::string message = error_of(with_experiment(bad.attributes).str());
  EXPECT_EQ(message, std::string("test.argos: /argos-configuration/framework/experiment@") + bad.path + ": " +
                         bad.problem + " (" + bad.allowed + ")");
}

INSTANTIATE_TEST_SUITE_P(
    Experiment, ScenarioBadNumbers,
    ::testing::Values(
        BadNumber{R"(length="1.5abc")", "length", "'1.5abc' is not a number", "a number in [0, 10000000]"},
        BadNumber{R"(length="abc")", "length", "'abc' is not a number", "a number in [0, 10000000]"},
        BadNumber{R"(length="")", "length", "empty value", "a number in [0, 10000000]"},
        BadNumber{R"(length="nan")", "length", "'nan' is not a finite number", "a number in [0, 10000000]"},
        BadNumber{R"(length="NaN")", "length", "'NaN' is not a finite number", "a number in [0, 10000000]"},
        BadNumber{R"(length="inf")", "length", "'inf' is not a finite number", "a number in [0, 10000000]"},
        BadNumber{R"(length="-infinity")", "length", "'-infinity' is not a finite number", "a number in [0, 10000000]"},
        BadNumber{R"(length="1e999")", "length", "'1e999' is out of range of a double", "a number in [0, 10000000]"},
        BadNumber{R"(length="0x10")", "length", "'0x10' is not a number", "a number in [0, 10000000]"},
        BadNumber{R"(length="1,5")", "length", "'1,5' is not a number", "a number in [0, 10000000]"},
        BadNumber{R"(length="-1")", "length", "'-1' is out of range", "a number in [0, 10000000]"},
        BadNumber{R"(length="1e8")", "length", "'1e8' is out of range", "a number in [0, 10000000]"},
        BadNumber{R"(ticks_per_second="0")", "ticks_per_second", "'0' is out of range", "an integer in [1, 1000]"},
        BadNumber{R"(ticks_per_second="1001")", "ticks_per_second", "'1001' is out of range",
                  "an integer in [1, 1000]"},
        BadNumber{R"(ticks_per_second="1.5")", "ticks_per_second", "'1.5' is not an integer",
                  "an integer in [1, 1000]"},
        BadNumber{R"(ticks_per_second="10abc")", "ticks_per_second", "'10abc' is not an integer",
                  "an integer in [1, 1000]"},
        BadNumber{R"(ticks_per_second="-10")", "ticks_per_second", "'-10' is negative", "an integer in [1, 1000]"},
        BadNumber{R"(ticks_per_second="1e2")", "ticks_per_second", "'1e2' is not an integer",
                  "an integer in [1, 1000]"},
        BadNumber{R"(random_seed="-1")", "random_seed", "'-1' is negative", "an integer in [0, 18446744073709551615]"},
        BadNumber{R"(random_seed="18446744073709551616")", "random_seed", "'18446744073709551616' is out of range",
                  "an integer in [0, 18446744073709551615]"},
        BadNumber{R"(random_seed="12 34")", "random_seed", "'12 34' is not an integer",
                  "an integer in [0, 18446744073709551615]"}));

TEST(ScenarioErrors, OutOfRangeValuesElsewhere) {
  Xml xml;
  xml.arena = R"(<foot-bot id="f" rab_range="0"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot@rab_range: '0' is out of range (a number in (0, 100])"});
  xml.arena = R"(<foot-bot id="f" rab_range="100.5"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"foot-bot@rab_range: '100.5' is out of range (a number in (0, 100])"});

  xml = Xml{};
  xml.tail = R"(<media><range_and_bearing id="rab" noise_std_dev="1.5"/></media>)";
  expect_error(xml, {"/argos-configuration/media/range_and_bearing@noise_std_dev: '1.5' is out of range "
                     "(a number in [0, 1])"});
  xml.tail = R"(<media><range_and_bearing id="rab" packet_drop_prob="NaN"/></media>)";
  expect_error(xml, {"range_and_bearing@packet_drop_prob: 'NaN' is not a finite number (a number in [0, 1])"});
  xml.tail = R"(<media><range_and_bearing id="rab" check_occlusions="yes"/></media>)";
  expect_error(xml, {"range_and_bearing@check_occlusions: 'yes' is not a boolean (true or false)"});
  xml.tail = R"(<physics_engines><dynamics2d id="d" iterations="0"/></physics_engines>)";
  expect_error(xml, {"/argos-configuration/physics_engines/dynamics2d@iterations: '0' is out of range "
                     "(an integer in [1, 100])"});
  xml.tail = R"(<cosimulation><time tick_deadline="0"/></cosimulation>)";
  expect_error(xml, {"/argos-configuration/cosimulation/time@tick_deadline: '0' is out of range "
                     "(a number in (0, 60])"});
  xml.tail = R"(<cosimulation><time liveliness_timeout="61"/></cosimulation>)";
  expect_error(xml, {"time@liveliness_timeout: '61' is out of range (a number in (0, 60])"});
  xml.tail = R"(<cosimulation><time reading_spread="0.95"/></cosimulation>)";
  expect_error(xml, {"/argos-configuration/cosimulation/time@reading_spread: '0.95' is out of range "
                     "(a number in [0, 0.9])"});
  xml.tail = R"(<cosimulation><output log_every="0"/></cosimulation>)";
  expect_error(xml, {"/argos-configuration/cosimulation/output@log_every: '0' is out of range "
                     "(an integer in [1, 100000])"});
  xml.tail = R"(<physics_engines><dynamics2d iterations="5"/></physics_engines>)";
  expect_error(xml, {"/argos-configuration/physics_engines/dynamics2d@id: missing required attribute 'id'"});

  xml = Xml{};
  xml.arena_attributes = R"(size="4,0,2")";
  expect_error(xml, {"/argos-configuration/arena@size: '4,0,2' is out of range (each of x,y,z a number in "
                     "(0, 10000] m)"});
  xml.framework = R"(<system threads="-1"/><experiment/>)";
  expect_error(xml, {"/argos-configuration/framework/system@threads: '-1' is negative (an integer in [0, 1024])"});
}

TEST(ScenarioErrors, WrongVectorArity) {
  Xml xml;
  xml.arena_attributes = R"(size="1,2")";
  expect_error(xml, {"test.argos: /argos-configuration/arena@size: '1,2' has 2 components "
                     "(3 comma-separated numbers x,y,z)"});
  xml.arena_attributes = R"(size="1,2,3,4")";
  expect_error(xml, {"/argos-configuration/arena@size: '1,2,3,4' has more than 3 components"});
  xml.arena_attributes = R"(size="4")";
  expect_error(xml, {"/argos-configuration/arena@size: '4' has 1 component (3 comma-separated numbers x,y,z)"});
  xml = Xml{};
  xml.arena = R"(<foot-bot id="f"><body position="0,0,abc"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot/body@position: '0,0,abc': z 'abc' is not a number "
                     "(3 comma-separated numbers x,y,z)"});
  xml.arena = R"(<foot-bot id="f"><body position="0,,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"body@position: '0,,0': y empty value"});
  xml.arena =
      R"(<foot-bot id="f"><body position="0,0,0" orientation="90,inf,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"body@orientation: '90,inf,0': pitch 'inf' is not a finite number "
                     "(3 comma-separated numbers yaw,pitch,roll)"});
}

// ---------------------------------------------------------------------------------------------------------
// Controllers

TEST(ScenarioErrors, ControllerMistakes) {
  Xml xml;
  xml.controllers = R"(<spring_damper_line id="sdl"/><eye_bot_circle id="sdl"/>)";
  expect_error(xml, {"/argos-configuration/controllers/eye_bot_circle@id: duplicate controller id 'sdl' "
                     "(already used by <spring_damper_line>; controller ids must be unique)"});
  xml.controllers = R"(<spring_damper_line/>)";
  expect_error(xml, {"/argos-configuration/controllers/spring_damper_line@id: missing required attribute 'id'"});
  xml.controllers = "";
  expect_error(xml, {"/argos-configuration/controllers: no controller defined"});
  xml.controllers = R"(<spring_damper_line id="sdl"><sensors><lidar implementation="default"/></sensors>
      </spring_damper_line>)";
  expect_error(xml, {"/argos-configuration/controllers/spring_damper_line/sensors/lidar: unknown device 'lidar' in "
                     "<sensors> (one of: positioning, footbot_proximity, range_and_bearing, footbot_motor_ground, "
                     "eyebot_altitude, colored_blob_omnidirectional_camera)"});
  xml.controllers = R"(<spring_damper_line id="sdl"><actuators><positioning/></actuators></spring_damper_line>)";
  expect_error(xml, {"actuators/positioning: unknown device 'positioning' in <actuators> (one of: "
                     "differential_steering, range_and_bearing, leds, quadrotor_position, quadrotor_speed)"});
  xml.controllers = R"(<spring_damper_line id="sdl"><actuators><leds/><leds/></actuators></spring_damper_line>)";
  expect_error(xml, {"actuators/leds[2]: duplicate device 'leds' (each device at most once)"});
  xml.controllers = R"(<spring_damper_line id="sdl"><params><wheel_turning max_speed="10"/></params>
      </spring_damper_line>)";
  expect_error(xml, {"/argos-configuration/controllers/spring_damper_line/params/wheel_turning: unknown element "
                     "'wheel_turning' in <params> (<params> takes no child elements)"});
  xml.controllers = R"(<spring_damper_line id="sdl"><state/></spring_damper_line>)";
  expect_error(xml, {"spring_damper_line/state: unknown element 'state'", "(one of: params, sensors, actuators)"});
  xml.controllers = R"(<spring-damper id="sdl"/>)";
  expect_error(xml, {"/argos-configuration/controllers/spring-damper: invalid controller name 'spring-damper'"});
}

TEST(ScenarioErrors, UnknownControllerReference) {
  Xml xml;
  xml.arena = R"(<foot-bot id="f"><body position="0,0,0"/><controller config="nope"/></foot-bot>)";
  expect_error(xml, {"test.argos: /argos-configuration/arena/foot-bot/controller@config: unknown controller 'nope' "
                     "(one of: sdl, ebc)"});
  xml.arena = R"(<distribute><position method="constant" values="0,0,0"/><orientation method="constant" values="0,0,0"/>
      <entity quantity="1"><eye-bot id="e"><controller config="ebc2"/></eye-bot></entity></distribute>)";
  expect_error(xml, {"/argos-configuration/arena/distribute/entity/eye-bot/controller@config: unknown controller "
                     "'ebc2'"});
}

// ---------------------------------------------------------------------------------------------------------
// Arena entities

TEST(ScenarioErrors, UnknownRobotKind) {
  Xml xml;
  xml.arena = R"(<kilobot id="k0"><body position="0,0,0"/><controller config="sdl"/></kilobot>)";
  expect_error(xml, {"test.argos: /argos-configuration/arena/kilobot: unknown entity 'kilobot' in <arena> "
                     "(one of: foot-bot, eye-bot, box, cylinder, floor, distribute)"});
  xml.arena = R"(<distribute><position method="constant" values="0,0,0"/><orientation method="constant" values="0,0,0"/>
      <entity quantity="1"><kilobot id="k"/></entity></distribute>)";
  expect_error(xml, {"/argos-configuration/arena/distribute/entity/kilobot: unknown element 'kilobot' in <entity> "
                     "(one of: foot-bot, eye-bot)"});
}

TEST(ScenarioErrors, InvalidAndDuplicateRobotIds) {
  Xml xml;
  xml.arena = R"(<foot-bot id="fb0"><body position="0,0,0"/><controller config="sdl"/></foot-bot>
      <foot-bot id="fb0"><body position="1,1,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"test.argos: /argos-configuration/arena/foot-bot[2]@id: duplicate robot id 'fb0' "
                     "(already used by /argos-configuration/arena/foot-bot[1]; ids must be unique)"});

  // A generated id clashing with a fixed robot.
  xml.arena = R"(<foot-bot id="fb1"><body position="0,0,0"/><controller config="sdl"/></foot-bot>
      <distribute><position method="uniform" min="-1,-1,0" max="1,1,0"/><orientation method="constant" values="0,0,0"/>
      <entity quantity="2"><foot-bot id="fb"><controller config="sdl"/></foot-bot></entity></distribute>)";
  expect_error(xml, {"/argos-configuration/arena/distribute/entity/foot-bot@id: duplicate robot id 'fb1' "
                     "(already used by /argos-configuration/arena/foot-bot; ids must be unique)"});

  // A robot named like a box.
  xml.arena = R"(<box id="w" size="0.1,0.1,0.1"><body position="1,1,0"/></box>
      <foot-bot id="w"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot@id: duplicate robot id 'w' (already used by "
                     "/argos-configuration/arena/box"});

  xml.arena = R"(<foot-bot id="fb-0"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot@id: invalid robot id 'fb-0' ([A-Za-z0-9_]{1,15}"});
  xml.arena = R"(<foot-bot id="abcdefghijklmnop"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"foot-bot@id: invalid robot id 'abcdefghijklmnop'"});
  xml.arena = R"(<foot-bot id=""><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"foot-bot@id: invalid robot id ''"});
  xml.arena =
      R"(<distribute><position method="uniform" min="-1,-1,0" max="1,1,0"/><orientation method="constant" values="0,0,0"/>
      <entity quantity="11"><foot-bot id="abcdefghijklmn"><controller config="sdl"/></foot-bot></entity></distribute>)";
  expect_error(xml, {"/argos-configuration/arena/distribute/entity/foot-bot@id: generated robot id "
                     "'abcdefghijklmn10' is longer than 15 characters"});
}

TEST(ScenarioErrors, NoRobot) {
  Xml xml;
  xml.arena = R"(<box id="b" size="1,1,1"><body position="0,0,0"/></box>)";
  expect_error(xml, {"test.argos: /argos-configuration/arena: no robot in the arena (at least one <foot-bot>, "
                     "<eye-bot> or <distribute>)"});
}

TEST(ScenarioErrors, OverlappingFixedRobots) {
  Xml xml;
  xml.arena = R"(<foot-bot id="fb0"><body position="0,0,0"/><controller config="sdl"/></foot-bot>
      <foot-bot id="fb1"><body position="0.1,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"test.argos: /argos-configuration/arena/foot-bot[2]/body@position: foot-bot 'fb1' at "
                     "(0.1, 0, 0) overlaps foot-bot 'fb0' at (0, 0, 0) (foot-bot bodies of radius 0.085 m must not "
                     "overlap)"});
  // Eye-bots are larger; a foot-bot and an eye-bot are in different layers and may share a spot.
  xml.arena = R"(<eye-bot id="e0"><body position="0,0,0"/><controller config="ebc"/></eye-bot>
      <foot-bot id="f"><body position="0,0,0"/><controller config="sdl"/></foot-bot>
      <eye-bot id="e1"><body position="0.4,0,1"/><controller config="ebc"/></eye-bot>)";
  expect_error(xml, {"/argos-configuration/arena/eye-bot[2]/body@position: eye-bot 'e1' at (0.4, 0, 1) overlaps "
                     "eye-bot 'e0'",
                     "(eye-bot bodies of radius 0.25 m must not overlap)"});
}

TEST(ScenarioErrors, RobotInABoxOrOutsideTheArena) {
  Xml xml;
  xml.arena = R"(<box id="wall" size="2,0.1,0.5"><body position="0,0.1,0"/></box>
      <foot-bot id="f"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot/body@position: foot-bot 'f' at (0, 0, 0) overlaps box "
                     "'wall' (a robot's footprint must be clear of boxes)"});
  // Rotated by 90 degrees, the same wall runs along y, clear of the robot.
  xml.arena = R"(<box id="wall" size="2,0.1,0.5"><body position="0.3,0,0" orientation="90,0,0"/></box>
      <foot-bot id="f"><body position="0,0,0"/><controller config="sdl"/></foot-bot>)";
  EXPECT_EQ(parse(xml).robots.size(), 1u);
  // An eye-bot flying above a wall is clear of it.
  xml.arena = R"(<box id="wall" size="2,0.1,0.5"><body position="0,0,0"/></box>
      <eye-bot id="e"><body position="0,0,0.6"/><controller config="ebc"/></eye-bot>)";
  EXPECT_EQ(parse(xml).robots.size(), 1u);

  xml.arena = R"(<foot-bot id="f"><body position="1.95,0,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"/argos-configuration/arena/foot-bot/body@position: foot-bot 'f' at (1.95, 0, 0) is outside "
                     "the arena (footprint inside the walls: |x - 0| + 0.085 <= 2, |y - 0| + 0.085 <= 2, "
                     "z in [0, 1.5])"});
  xml.arena = R"(<eye-bot id="e"><body position="0,0,1.6"/><controller config="ebc"/></eye-bot>)";
  expect_error(xml, {"eye-bot/body@position: eye-bot 'e' at (0, 0, 1.6) is outside the arena"});
  xml.arena = R"(<eye-bot id="e"><body position="0,0,-0.1"/><controller config="ebc"/></eye-bot>)";
  expect_error(xml, {"eye-bot/body@position: '0,0,-0.1': an eye-bot cannot start below the floor (z >= 0, "
                     "0 = landed)"});
  xml.arena = R"(<foot-bot id="f"><body position="0,0,0.2"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"foot-bot/body@position: '0,0,0.2': a foot-bot stands on the floor (z = 0)"});
  xml.arena = R"(<foot-bot id="f"><body position="0,0,0" orientation="0,10,0"/><controller config="sdl"/></foot-bot>)";
  expect_error(xml, {"foot-bot/body@orientation: '0,10,0': a foot-bot cannot be pitched or rolled "
                     "(\"yaw,0,0\" in degrees)"});
}

TEST(ScenarioErrors, BoxMistakes) {
  Xml xml;
  xml.arena = R"(<box id="b" size="1,1,1" movable="true"><body position="1,1,0"/></box>)" + Xml{}.arena;
  expect_error(xml, {"/argos-configuration/arena/box@movable: movable boxes are not supported (false: boxes are "
                     "static walls)"});
  xml.arena = R"(<box id="b" size="1,1,1" mass="2"><body position="1,1,0"/></box>)" + Xml{}.arena;
  expect_error(xml, {"/argos-configuration/arena/box@mass: unknown attribute 'mass' (one of: id, size, movable)"});
  xml.arena = R"(<box id="b" size="1,1,1"/>)" + Xml{}.arena;
  expect_error(xml, {"/argos-configuration/arena/box/body: missing required element <body>"});
  xml.arena = R"(<box id="b" size="1,-1,1"><body position="1,1,0"/></box>)" + Xml{}.arena;
  expect_error(xml, {"/argos-configuration/arena/box@size: '1,-1,1' is out of range"});
  xml.arena = R"(<box id="b" size="1,1,1"><body position="1,1,0" orientation="0,0,5"/></box>)" + Xml{}.arena;
  expect_error(xml, {"/argos-configuration/arena/box/body@orientation: '0,0,5': a box cannot be pitched or rolled"});
  xml.arena =
      R"(<box id="a" size="1,1,1"><body position="1,1,0"/></box><box id="a" size="1,1,1"><body position="-1,1,0"/></box>)" +
      Xml{}.arena;
  expect_error(xml, {"/argos-configuration/arena/box[2]@id: duplicate entity id 'a' (already used by "
                     "/argos-configuration/arena/box[1]"});
}

// ---------------------------------------------------------------------------------------------------------
// distribute

TEST(ScenarioErrors, UnresolvableDistribute) {
  Xml xml;
  xml.arena_attributes = R"(size="1,1,1")";
  xml.arena = R"(<distribute><position method="uniform" min="-0.5,-0.5,0" max="0.5,0.5,0"/>
      <orientation method="uniform" min="0,0,0" max="360,0,0"/>
      <entity quantity="100" max_trials="50"><foot-bot id="fb"><controller config="sdl"/></foot-bot></entity>
    </distribute>)";
  const std::string message = error_of(xml.str());
  EXPECT_CONTAINS(message,
                  "test.argos: /argos-configuration/arena/distribute/entity@max_trials: cannot place "
                  "foot-bot 'fb");
  EXPECT_CONTAINS(message, "within max_trials=50 draws; the last one ");
  EXPECT_CONTAINS(message,
                  "(a pose inside the arena, clear of boxes and of robots already placed: widen the "
                  "distribution, lower quantity or raise max_trials)");
}

TEST(ScenarioErrors, DistributeMistakes) {
  auto distribute = [](const std::string& position, const std::string& orientation, const std::string& entity) {
    Xml xml;
    xml.arena = "<distribute>" + position + orientation + entity + "</distribute>";
    return xml;
  };
  const std::string uniform = R"(<position method="uniform" min="-1,-1,0" max="1,1,0"/>)";
  const std::string yaw = R"(<orientation method="uniform" min="0,0,0" max="360,0,0"/>)";
  const std::string entity = R"(<entity quantity="2"><foot-bot id="fb"><controller config="sdl"/></foot-bot></entity>)";

  expect_error(distribute(R"(<position method="grid" center="0,0,0"/>)", yaw, entity),
               {"/argos-configuration/arena/distribute/position@method: unknown distribution method 'grid' "
                "(uniform, gaussian or constant)"});
  expect_error(distribute(R"(<position method="uniform" min="-1,-1,0"/>)", yaw, entity),
               {"/argos-configuration/arena/distribute/position@max: missing required attribute 'max'"});
  expect_error(distribute(R"(<position method="uniform" min="-1,-1,0" max="1,1,0" mean="0,0,0"/>)", yaw, entity),
               {"distribute/position@mean: unknown attribute 'mean' (one of: method, min, max)"});
  expect_error(distribute(R"(<position method="uniform" min="1,-1,0" max="-1,1,0"/>)", yaw, entity),
               {"distribute/position@max: '-1,1,0' is below min '1,-1,0' (max >= min in every component)"});
  expect_error(distribute(R"(<position method="gaussian" mean="0,0,0" std_dev="-1,1,0"/>)", yaw, entity),
               {"distribute/position@std_dev: '-1,1,0' has a negative component"});
  expect_error(distribute(R"(<position method="uniform" min="-1,-1,0" max="1,1,1"/>)", yaw, entity),
               {"/argos-configuration/arena/distribute/position: foot-bots stand on the floor: the z component "
                "must always be 0"});
  expect_error(distribute(uniform, R"(<orientation method="uniform" min="0,0,0" max="360,10,0"/>)", entity),
               {"/argos-configuration/arena/distribute/orientation: robots cannot be pitched or rolled"});
  expect_error(distribute(uniform, "", entity),
               {"/argos-configuration/arena/distribute/orientation: missing required element <orientation>"});
  expect_error(distribute(uniform, yaw, ""),
               {"/argos-configuration/arena/distribute/entity: missing required element <entity>"});
  expect_error(
      distribute(uniform, yaw,
                 R"(<entity quantity="0"><foot-bot id="fb"><controller config="sdl"/></foot-bot></entity>)"),
      {"/argos-configuration/arena/distribute/entity@quantity: '0' is out of range (an integer in [1, 10000])"});
  expect_error(distribute(uniform, yaw, R"(<entity><foot-bot id="fb"><controller config="sdl"/></foot-bot></entity>)"),
               {"/argos-configuration/arena/distribute/entity@quantity: missing required attribute 'quantity'"});
  expect_error(distribute(uniform, yaw, R"(<entity quantity="2"/>)"),
               {"/argos-configuration/arena/distribute/entity: no robot template (exactly one <foot-bot> or "
                "<eye-bot> inside <entity>)"});
  expect_error(distribute(uniform, yaw,
                          R"(<entity quantity="1"><foot-bot id="a"><controller config="sdl"/></foot-bot>)"
                          R"(<foot-bot id="b"><controller config="sdl"/></foot-bot></entity>)"),
               {"/argos-configuration/arena/distribute/entity: more than one robot template"});
  expect_error(distribute(uniform, yaw,
                          R"(<entity quantity="1"><foot-bot id="a"><body position="0,0,0"/><controller config="sdl"/>)"
                          R"(</foot-bot></entity>)"),
               {"/argos-configuration/arena/distribute/entity/foot-bot/body: a distributed robot takes its pose from "
                "the distribution"});
  expect_error(distribute(uniform, yaw,
                          R"(<entity quantity="9999"><foot-bot id="a"><controller config="sdl"/></foot-bot></entity>)"
                          R"(</distribute><distribute>)" +
                              uniform + yaw + entity),
               {"/argos-configuration/arena/distribute[2]/entity@quantity: too many robots: 10001 so far "
                "(at most 10000 robots per scenario)"});
}

// ---------------------------------------------------------------------------------------------------------
// cosimulation, and messages that stay one line

TEST(ScenarioErrors, BadTimeMode) {
  Xml xml;
  xml.tail = R"(<cosimulation><time mode="fast"/></cosimulation>)";
  expect_error(xml, {"test.argos: /argos-configuration/cosimulation/time@mode: unknown time mode 'fast' "
                     "(lockstep or realtime)"});
  xml.tail = R"(<cosimulation><time mode="Lockstep"/></cosimulation>)";
  expect_error(xml, {"time@mode: unknown time mode 'Lockstep'"});
}

TEST(ScenarioErrors, HostileValuesStayOnOneLine) {
  // A literal newline in an attribute value, a very long value, and a file name with a newline.
  const std::string message = error_of(with_experiment("length=\"1\n2\"").str());
  EXPECT_CONTAINS(message, "experiment@length: '1?2' is not a number");
  const std::string long_value = "0." + std::string(10000, '7');
  const std::string long_message = error_of(with_experiment("length=\"" + long_value + "x\"").str());
  EXPECT_LT(long_message.size(), 300u);
  EXPECT_CONTAINS(long_message, "...' is not a number");
  try {
    parse_scenario(with_experiment("length=\"x\"").str(), "odd\nname.argos");
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& error) {
    EXPECT_STREQ(error.what(),
                 "odd?name.argos: /argos-configuration/framework/experiment@length: 'x' is not a "
                 "number (a number in [0, 10000000])");
  }
}

}  // namespace
}  // namespace swarm::scenario
