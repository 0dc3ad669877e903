// The controller registry and resolve_params: what exists, the defaults, and one-line errors for bad values.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/eye_bot_circle.hpp"
#include "robot_agent/controllers/line_formation.hpp"

namespace swarm::agent {
namespace {

const ControllerInfo& line() { return *find_controller("spring_damper_line"); }
const ControllerInfo& circle() { return *find_controller("eye_bot_circle"); }

std::string error_of(const ControllerInfo& info, const Params& params) {
  try {
    resolve_params(info, params);
  } catch (const ParameterError& error) {
    return error.what();
  }
  return "";
}

ControllerContext context_for(const std::string& id) {
  ControllerContext context;
  context.robot_id = id;
  return context;
}

TEST(Registry, ListsEveryController) {
  ASSERT_EQ(controller_registry().size(), 9u);
  ASSERT_NE(find_controller("footbot_diffusion"), nullptr);
  ASSERT_NE(find_controller("spring_damper_line"), nullptr);
  ASSERT_NE(find_controller("eye_bot_circle"), nullptr);
  EXPECT_EQ(find_controller("nope"), nullptr);
  EXPECT_EQ(line().kind, Kind::FootBot);
  EXPECT_TRUE(static_cast<bool>(line().make_foot_bot));
  EXPECT_FALSE(static_cast<bool>(line().make_eye_bot));
  EXPECT_EQ(circle().kind, Kind::EyeBot);
  EXPECT_TRUE(static_cast<bool>(circle().make_eye_bot));
  EXPECT_FALSE(static_cast<bool>(circle().make_foot_bot));
  EXPECT_FALSE(line().description.empty());
  EXPECT_FALSE(circle().description.empty());
}

TEST(Registry, ListsTheBehaviours) {
  for (const char* name : {"spring_damper_lattice", "spring_damper_circle", "spring_damper_leader", "aggregation",
                           "dispersion", "flocking"}) {
    const ControllerInfo* info = find_controller(name);
    ASSERT_NE(info, nullptr) << name;
    EXPECT_EQ(info->kind, Kind::FootBot) << name;
    EXPECT_TRUE(static_cast<bool>(info->make_foot_bot)) << name;
    EXPECT_FALSE(static_cast<bool>(info->make_eye_bot)) << name;
    EXPECT_FALSE(info->description.empty()) << name;
    // Every one builds with its defaults, and rejects an unknown parameter.
    EXPECT_NE(info->make_foot_bot({}, context_for("fb3")), nullptr) << name;
    EXPECT_THROW(info->make_foot_bot({{"bogus", "1"}}, context_for("fb3")), ParameterError) << name;
    EXPECT_THROW(info->make_foot_bot({}, context_for("footbot")), ParameterError) << name;
  }
  const auto names_of = [](const char* controller) {
    std::set<std::string> names;
    for (const ParamInfo& param : find_controller(controller)->params) names.insert(param.name);
    return names;
  };
  const auto lattice = names_of("spring_damper_lattice");
  for (const char* name : {"k", "c", "lambda", "d0", "sensing_range", "k_aggregate", "aggregate_below", "k_avoid",
                           "drag", "neighbour_timeout", "rate_filter"}) {
    EXPECT_TRUE(lattice.count(name)) << name;
  }
  const auto circle_names = names_of("spring_damper_circle");
  for (const char* name : {"k", "c", "lambda", "radius", "centre_x", "centre_y", "count", "k_radial"}) {
    EXPECT_TRUE(circle_names.count(name)) << name;
  }
  EXPECT_FALSE(circle_names.count("d0")) << "the rest length is the chord";
  const auto leader = names_of("spring_damper_leader");
  for (const char* name : {"k", "c", "d0", "leader_id", "leader_vx", "leader_vy", "leader_start", "leader_stop",
                           "leader_accel", "feedforward", "k_rejoin"}) {
    EXPECT_TRUE(leader.count(name)) << name;
  }
  EXPECT_TRUE(names_of("aggregation").count("stop_distance"));
  EXPECT_TRUE(names_of("dispersion").count("distance"));
  for (const char* name : {"cruise_speed", "flock_range", "separation", "w_alignment", "w_cohesion", "w_separation",
                           "goal_x", "goal_y", "w_goal"}) {
    EXPECT_TRUE(names_of("flocking").count(name)) << name;
  }
  EXPECT_FALSE(names_of("flocking").count("max_speed")) << "named cruise_speed";
}

TEST(Registry, BehaviourDefaults) {
  const auto lattice = resolve_params(*find_controller("spring_damper_lattice"), {});
  EXPECT_EQ(lattice.at("k"), 7.0);
  EXPECT_EQ(lattice.at("c"), 1.0);
  EXPECT_EQ(lattice.at("lambda"), 4.0);
  EXPECT_EQ(lattice.at("d0"), 1.0);
  EXPECT_EQ(lattice.at("sensing_range"), 1.2);
  const auto circle_values = resolve_params(*find_controller("spring_damper_circle"), {});
  EXPECT_EQ(circle_values.at("radius"), 2.0);
  EXPECT_EQ(circle_values.at("count"), 0.0);
  const auto leader = resolve_params(*find_controller("spring_damper_leader"), {});
  EXPECT_EQ(leader.at("leader_vx"), 0.1);
  EXPECT_EQ(leader.at("leader_id"), 0.0);
}

TEST(Factories, LatticeSensingRangeRule) {
  try {
    find_controller("spring_damper_lattice")->make_foot_bot({{"sensing_range", "2"}}, context_for("fb1"));
    FAIL() << "sensing_range 2 accepted";
  } catch (const ParameterError& error) {
    EXPECT_STREQ(error.what(),
                 "controller 'spring_damper_lattice': sensing_range = 2 must lie strictly between d0 = 1 and d0 "
                 "sqrt(3) = 1.73205 (eq. 15: links to nearest neighbours only)");
  }
  // SR scales with d0: 1.2 m is below d0 = 1.5 m.
  EXPECT_THROW(find_controller("spring_damper_lattice")->make_foot_bot({{"d0", "1.5"}}, context_for("fb1")),
               ParameterError);
  EXPECT_NE(find_controller("spring_damper_lattice")
                ->make_foot_bot({{"d0", "1.5"}, {"sensing_range", "1.8"}}, context_for("fb1")),
            nullptr);
  EXPECT_THROW(find_controller("spring_damper_leader")->make_foot_bot({{"sensing_range", "0.5"}}, context_for("fb1")),
               ParameterError);
}

TEST(Registry, ParamsAreDocumentedAndDefaultsInRange) {
  for (const ControllerInfo& info : controller_registry()) {
    std::set<std::string> names;
    for (const ParamInfo& param : info.params) {
      EXPECT_TRUE(names.insert(param.name).second) << info.name << ": duplicate " << param.name;
      EXPECT_FALSE(param.doc.empty()) << param.name;
      EXPECT_LE(param.min, param.default_value) << param.name;
      EXPECT_LE(param.default_value, param.max) << param.name;
    }
  }
  std::set<std::string> line_names;
  for (const ParamInfo& param : line().params) line_names.insert(param.name);
  for (const char* name : {"k", "c", "lambda", "d0", "sensing_range", "k_bend", "k_avoid", "k_gather", "drag",
                           "max_speed", "max_turn_rate", "max_wheel_speed", "wheel_mass", "body_mass",
                           "half_axle", "wheel_radius", "neighbour_timeout", "rate_filter"}) {
    EXPECT_TRUE(line_names.count(name)) << name;
  }
  std::set<std::string> circle_names;
  for (const ParamInfo& param : circle().params) circle_names.insert(param.name);
  for (const char* name : {"altitude", "radius", "orbit_speed", "centre_x", "centre_y", "k_spacing", "k_radial",
                           "max_speed", "altitude_tolerance", "neighbour_timeout"}) {
    EXPECT_TRUE(circle_names.count(name)) << name;
  }
}

TEST(ResolveParams, MissingTakeTheDefaults) {
  const auto values = resolve_params(line(), {});
  EXPECT_EQ(values.at("k"), 7.0);
  EXPECT_EQ(values.at("c"), 1.0);
  EXPECT_EQ(values.at("lambda"), 4.0);
  EXPECT_EQ(values.at("d0"), 1.0);
  EXPECT_EQ(values.at("sensing_range"), 3.0);
  const LineFormationParams params = line_formation_params(values);
  const LineFormationParams defaults = default_line_formation_params();
  EXPECT_EQ(params.drive.drag, defaults.drive.drag);
  EXPECT_EQ(params.k_bend, defaults.k_bend);
  EXPECT_EQ(params.drive.wheel_radius, 0.032);
  const auto circle_values = resolve_params(circle(), {});
  EXPECT_EQ(circle_values.at("altitude"), 3.0);
  EXPECT_EQ(circle_values.at("radius"), 1.5);
  EXPECT_EQ(circle_values.at("orbit_speed"), 0.3);
}

TEST(ResolveParams, ParsesNumbers) {
  const auto values = resolve_params(line(), {{"k", "15"}, {"c", " 1.5 "}, {"lambda", "+4e0"}, {"d0", "0.9"}});
  EXPECT_EQ(values.at("k"), 15.0);
  EXPECT_EQ(values.at("c"), 1.5);
  EXPECT_EQ(values.at("lambda"), 4.0);
  EXPECT_EQ(values.at("d0"), 0.9);
  const LineFormationParams params = line_formation_params(values);
  EXPECT_EQ(params.drive.k, 15.0);
  EXPECT_EQ(params.drive.c, 1.5);
}

TEST(ResolveParams, UnknownName) {
  const std::string message = error_of(line(), {{"x", "1"}});
  EXPECT_EQ(message.rfind("unknown parameter 'x' for controller 'spring_damper_line' (known: k, c, lambda, d0, ", 0),
            0u)
      << message;
  EXPECT_NE(message.find("wheel_radius)"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(ResolveParams, NotAFiniteNumber) {
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "abc", "7x", "7 7", "", "1e999", "0x", "--1"}) {
    EXPECT_EQ(error_of(line(), {{"k", bad}}),
              std::string("parameter 'k' of 'spring_damper_line': '") + bad + "' is not a finite number")
        << bad;
  }
}

TEST(ResolveParams, OutOfRange) {
  EXPECT_EQ(error_of(line(), {{"k", "-1"}}),
            "controller 'spring_damper_line': parameter 'k' = -1 is out of range [0, 1000]");
  EXPECT_EQ(error_of(line(), {{"k", "1001"}}),
            "controller 'spring_damper_line': parameter 'k' = 1001 is out of range [0, 1000]");
  EXPECT_EQ(error_of(circle(), {{"radius", "0"}}),
            "controller 'eye_bot_circle': parameter 'radius' = 0 is out of range [0.1, 1000]");
  // The bounds themselves are allowed.
  EXPECT_EQ(error_of(line(), {{"k", "0"}}), "");
  EXPECT_EQ(error_of(line(), {{"k", "1000"}}), "");
}

TEST(Factories, BuildControllers) {
  const auto foot_bot = line().make_foot_bot({{"k", "15"}, {"c", "1.5"}}, context_for("fb1"));
  ASSERT_NE(foot_bot, nullptr);
  const auto eye_bot = circle().make_eye_bot({{"radius", "2"}}, context_for("eb0"));
  ASSERT_NE(eye_bot, nullptr);
}

TEST(Factories, CrossParameterRuleAndBadIds) {
  try {
    line().make_foot_bot({{"sensing_range", "0.8"}}, context_for("fb1"));
    FAIL() << "sensing_range <= d0 accepted";
  } catch (const ParameterError& error) {
    EXPECT_STREQ(error.what(), "controller 'spring_damper_line': sensing_range = 0.8 must be greater than d0 = 1");
  }
  EXPECT_THROW(line().make_foot_bot({{"k", "nan"}}, context_for("fb1")), ParameterError);
  EXPECT_THROW(line().make_foot_bot({}, context_for("footbot")), ParameterError);
  EXPECT_THROW(circle().make_eye_bot({}, context_for("eb")), ParameterError);
  EXPECT_THROW(circle().make_eye_bot({{"bogus", "1"}}, context_for("eb1")), ParameterError);
}

}  // namespace
}  // namespace swarm::agent

namespace swarm::agent {
namespace {

RobotPlan plan_for(const std::string& id, std::size_t position, std::size_t count) {
  RobotPlan plan;
  plan.robot_id = id;
  plan.position = position;
  plan.robot_count = count;
  return plan;
}

std::string check_error(const ControllerInfo& info, const RobotPlan& plan) {
  try {
    check_robot(info, plan);
  } catch (const ParameterError& error) {
    return error.what();
  }
  return "";
}

// The thesis' controllers speak the range-and-bearing protocol of rab_protocol.hpp, whose sender index is one
// byte: the registry says so before any agent starts, in the words the agent would have exited with.
TEST(CheckRobot, RangeAndBearingControllersNeedAOneByteIndex) {
  for (const char* name : {"spring_damper_line", "eye_bot_circle", "spring_damper_lattice", "spring_damper_circle",
                           "spring_damper_leader", "aggregation", "dispersion", "flocking"}) {
    const ControllerInfo& info = *find_controller(name);
    ASSERT_TRUE(static_cast<bool>(info.check_robot)) << name;
    EXPECT_EQ(check_error(info, plan_for("fb254", 254, 1000)), "") << name;
    EXPECT_EQ(check_error(info, plan_for("fb255", 255, 1000)),
              "index 255 does not fit the one-byte range-and-bearing index (0..254)")
        << name;
    EXPECT_EQ(check_error(info, plan_for("eb1000", 999, 1000)),
              "index 1000 does not fit the one-byte range-and-bearing index (0..254)")
        << name;
    EXPECT_EQ(check_error(info, plan_for("leader", 0, 1)),
              "its id has no trailing digits: the range-and-bearing protocol needs an index (e.g. fb2)")
        << name;
  }
}

TEST(CheckRobot, DiffusionDrivesAnyRobot) {
  const ControllerInfo& info = *find_controller("footbot_diffusion");
  EXPECT_FALSE(static_cast<bool>(info.check_robot));
  EXPECT_EQ(check_error(info, plan_for("fb9999", 9999, 10000)), "");
}

// The agent's own refusal (its factory) and the up-front check agree.
TEST(CheckRobot, AgreesWithTheFactory) {
  const ControllerInfo& info = *find_controller("spring_damper_line");
  EXPECT_THROW(info.make_foot_bot({}, context_for("fb300")), ParameterError);
  EXPECT_NE(check_error(info, plan_for("fb300", 300, 301)), "");
  EXPECT_NE(info.make_foot_bot({}, context_for("fb254")), nullptr);
  EXPECT_EQ(check_error(info, plan_for("fb254", 254, 301)), "");
}

}  // namespace
}  // namespace swarm::agent
