// The controllers this binary knows, with their parameters, and the one place parameters are parsed.
#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/eye_bot_circle.hpp"
#include "robot_agent/controllers/line_formation.hpp"

namespace swarm::agent {

namespace {

constexpr const char* kLine = "spring_damper_line";
constexpr const char* kCircle = "eye_bot_circle";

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
  circle.make_eye_bot = [](const Params& params, const ControllerContext& context) {
    return make_eye_bot_circle(resolve_params(*find_controller(kCircle), params), context);
  };
  registry.push_back(std::move(circle));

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
