// The controllers this binary knows, with their parameters, and the one place parameters are parsed.
#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/aggregation.hpp"
#include "robot_agent/controllers/circle_formation.hpp"
#include "robot_agent/controllers/dispersion.hpp"
#include "robot_agent/controllers/footbot_diffusion.hpp"
#include "robot_agent/controllers/eye_bot_circle.hpp"
#include "robot_agent/controllers/flocking.hpp"
#include "robot_agent/controllers/lattice.hpp"
#include "robot_agent/controllers/leader_following.hpp"
#include "robot_agent/controllers/line_formation.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::agent {

namespace {

constexpr const char* kLine = "spring_damper_line";
constexpr const char* kCircle = "eye_bot_circle";

using FootBotMaker = std::unique_ptr<FootBotController> (*)(const std::map<std::string, double>&,
                                                            const ControllerContext&);

// A foot-bot controller whose factory resolves its parameters against its own registry entry; check_robot as
// ControllerInfo::check_robot.
ControllerInfo foot_bot(const char* name, std::string description, std::vector<ParamInfo> params,
                        FootBotMaker make, std::function<void(const RobotPlan&)> check_robot) {
  ControllerInfo info;
  info.name = name;
  info.kind = Kind::FootBot;
  info.description = std::move(description);
  info.params = std::move(params);
  info.check_robot = std::move(check_robot);
  info.make_foot_bot = [name = std::string(name), make](const Params& given, const ControllerContext& context) {
    return make(resolve_params(*find_controller(name), given), context);
  };
  return info;
}

std::string trim(std::string_view text) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (!text.empty() && space(text.front())) text.remove_prefix(1);
  while (!text.empty() && space(text.back())) text.remove_suffix(1);
  return std::string(text);
}

// The whole of `text` (surrounding blanks aside) as a finite number, locale-independent.
bool parse_finite(const std::string& text, double& value) {
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  if (digits.empty()) return false;
  const char* end = digits.data() + digits.size();
  const auto [stop, error] = std::from_chars(digits.data(), end, value);
  return error == std::errc() && stop == end && std::isfinite(value);
}

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::vector<ControllerInfo> build_registry() {
  std::vector<ControllerInfo> registry;

  ControllerInfo line;
  line.name = kLine;
  line.kind = Kind::FootBot;
  line.description =
      "foot-bots form a straight line with equal spacing d0: a chain of virtual spring-dampers ordered by index "
      "(thesis eqs. 13-19), decentralised over range-and-bearing, with proximity avoidance";
  line.params = line_formation_param_infos();
  line.check_robot = rab::check_robot;
  line.make_foot_bot = [](const Params& params, const ControllerContext& context) {
    return make_line_formation(resolve_params(*find_controller(kLine), params), context);
  };
  registry.push_back(std::move(line));

  ControllerInfo circle;
  circle.name = kCircle;
  circle.kind = Kind::EyeBot;
  circle.description =
      "eye-bots take off and spread evenly on a circle about a centre, orbiting at constant speed; spacing "
      "emerges from the gaps to the neighbours heard by range-and-bearing (no assigned slots)";
  circle.params = eye_bot_circle_param_infos();
  circle.check_robot = rab::check_robot;
  circle.make_eye_bot = [](const Params& params, const ControllerContext& context) {
    return make_eye_bot_circle(resolve_params(*find_controller(kCircle), params), context);
  };
  registry.push_back(std::move(circle));

  registry.push_back(foot_bot(
      "spring_damper_lattice",
      "foot-bots form a triangular (hexagonal) lattice with spacing d0: the thesis' nearest-neighbour mesh, links "
      "to every foot-bot within sensing_range (d0 < SR < d0 sqrt 3, eqs. 13-19), with an aggregation pull for "
      "robots with few links",
      lattice_param_infos(), make_lattice, rab::check_robot));
  registry.push_back(foot_bot(
      "spring_damper_circle",
      "foot-bots spread evenly on a circle about a centre: a radial spring to the circle and spring-dampers to the "
      "two angular neighbours, rest length the chord 2 R sin(pi / N), N given or estimated from the gaps",
      circle_formation_param_infos(), make_circle_formation, rab::check_robot));
  registry.push_back(foot_bot(
      "spring_damper_leader",
      "leader following (the mesh method's second case): the leader (index leader_id) drives a straight path, "
      "the followers link to their nearest and second-nearest foot-bots with spring-dampers and follow",
      leader_following_param_infos(), make_leader_following, rab::check_robot));
  registry.push_back(foot_bot(
      "aggregation",
      "foot-bots gather into one cluster: each moves toward the centroid of the foot-bots it hears and stops "
      "close to it or when blocked by its neighbours (proximity)",
      aggregation_param_infos(), make_aggregation, rab::check_robot));
  registry.push_back(foot_bot(
      "dispersion",
      "foot-bots spread out: each moves away from the foot-bots it hears within `distance` and stops when none is",
      dispersion_param_infos(), make_dispersion, rab::check_robot));
  registry.push_back(foot_bot(
      "flocking",
      "Reynolds flocking: alignment with the headings the flockmates broadcast, cohesion, separation, an "
      "optional common goal direction, at a cruise speed",
      flocking_param_infos(), make_flocking, rab::check_robot));
  registry.push_back(foot_bot(
      "footbot_diffusion",
      "ARGoS' footbot_diffusion example: drive straight, turn away from what the 24 proximity sensors see; sends a "
      "10-byte range-and-bearing message every tick (the scale benchmarks' workload)",
      diffusion_param_infos(), make_diffusion,
      nullptr));  // its message carries a 32-bit index: any robot id

  return registry;
}

}  // namespace

const std::vector<ControllerInfo>& controller_registry() {
  static const std::vector<ControllerInfo> registry = build_registry();
  return registry;
}

const ControllerInfo* find_controller(const std::string& name) {
  for (const ControllerInfo& info : controller_registry()) {
    if (info.name == name) return &info;
  }
  return nullptr;
}

void check_robot(const ControllerInfo& info, const RobotPlan& robot) {
  if (info.check_robot) info.check_robot(robot);
}

std::map<std::string, double> resolve_params(const ControllerInfo& info, const Params& params) {
  for (const auto& [name, text] : params) {
    bool known = false;
    for (const ParamInfo& param : info.params) known = known || param.name == name;
    if (!known) {
      std::string names;
      for (const ParamInfo& param : info.params) names += (names.empty() ? "" : ", ") + param.name;
      throw ParameterError("unknown parameter '" + name + "' for controller '" + info.name + "' (known: " +
                           names + ")");
    }
  }
  std::map<std::string, double> values;
  for (const ParamInfo& param : info.params) {
    const auto given = params.find(param.name);
    if (given == params.end()) {
      values[param.name] = param.default_value;
      continue;
    }
    const std::string text = trim(given->second);
    double value = 0;
    if (!parse_finite(text, value)) {
      throw ParameterError("parameter '" + param.name + "' of '" + info.name + "': '" + given->second +
                           "' is not a finite number");
    }
    if (value < param.min || value > param.max) {
      throw ParameterError("controller '" + info.name + "': parameter '" + param.name + "' = " + text +
                           " is out of range [" + number(param.min) + ", " + number(param.max) + "]");
    }
    values[param.name] = value;
  }
  return values;
}

}  // namespace swarm::agent
