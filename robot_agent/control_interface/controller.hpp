#pragma once
// A robot controller: readings in, actions out, once per tick. Pure, apart from its own memory: it must not
// read the wall clock (time comes from the readings) and seeds any randomness from the seed it is given.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "robot_agent/control_interface/readings.hpp"

namespace swarm::agent {

enum class Kind { FootBot, EyeBot };

struct ParameterError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class FootBotController {
 public:
  virtual ~FootBotController() = default;
  virtual FootBotActions step(const FootBotReadings& readings) = 0;
};

class EyeBotController {
 public:
  virtual ~EyeBotController() = default;
  virtual EyeBotActions step(const EyeBotReadings& readings) = 0;
};

// What a controller is told at creation, besides its parameters.
struct ControllerContext {
  std::string robot_id;      // e.g. "fb2"
  std::uint64_t seed = 0;    // derived from (scenario seed, robot id)
  double tick_period = 0.1;  // s, 1 / ticks_per_second
};

using Params = std::map<std::string, std::string>;

// One parameter as the registry lists it.
struct ParamInfo {
  std::string name;
  double default_value;
  double min;
  double max;
  std::string doc;
};

// A robot a controller is to drive, as the scenario describes it before any process starts: what a controller
// can check up front (ControllerInfo::check_robot) instead of failing in its agent at start-up.
struct RobotPlan {
  std::string robot_id;                   // e.g. "fb300"
  std::size_t position = 0;               // its place among the scenario's robots, 0-based
  std::size_t robot_count = 0;            // robots in the scenario, of every kind
  std::map<std::string, double> params;   // resolved (resolve_params): every parameter, defaults filled in
};

struct ControllerInfo {
  std::string name;
  Kind kind;
  std::string description;
  std::vector<ParamInfo> params;
  // Throws ParameterError, one line naming the constraint (without the robot's id: the caller names it), if
  // this controller cannot drive `robot`. Empty: it drives any robot of its kind.
  std::function<void(const RobotPlan& robot)> check_robot;
  std::function<std::unique_ptr<FootBotController>(const Params&, const ControllerContext&)> make_foot_bot;
  std::function<std::unique_ptr<EyeBotController>(const Params&, const ControllerContext&)> make_eye_bot;
};

// Every controller this binary knows, for `swarm_agent --list` and the orchestrator's up-front validation.
const std::vector<ControllerInfo>& controller_registry();
const ControllerInfo* find_controller(const std::string& name);

// Reads params against `info`: unknown names, non-numbers, NaN/inf and out-of-range values throw
// ParameterError with one line naming the parameter and its allowed range. Missing ones take the default.
std::map<std::string, double> resolve_params(const ControllerInfo& info, const Params& params);

// info.check_robot(robot) if info has one: throws ParameterError if the controller cannot drive the robot.
void check_robot(const ControllerInfo& info, const RobotPlan& robot);

}  // namespace swarm::agent
