#include "world/catalog.hpp"

#include <cstdio>

#include "scenario/catalog.hpp"

namespace swarm::world {
namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

std::string number(double value, const char* unit = "") {
  char text[64];
  std::snprintf(text, sizeof text, "%g%s%s", value, *unit ? " " : "", unit);
  return text;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> model_parameters(const std::string& category, const std::string& name,
                                                                  const WorldParams& params) {
  if (category == "robot" && name == "foot-bot") {
    return {{"body radius", number(params.ground.foot_bot_radius, "m")},
            {"body height", number(params.foot_bot_height, "m")},
            {"mass", number(params.ground.foot_bot_mass, "kg")},
            {"wheel radius r", number(params.drive.wheel_radius, "m")},
            {"half axle l", number(params.drive.half_axle, "m")},
            {"max wheel speed", number(params.drive.max_wheel_speed, "rad/s")},
            {"max motor torque", number(params.drive.max_torque, "N m")}};
  }
  if (category == "robot" && name == "eye-bot") {
    return {{"radius", number(params.airframe.radius, "m")},
            {"mass", number(params.airframe.mass, "kg")},
            {"max thrust", number(params.airframe.max_thrust, "N")},
            {"max tilt", number(params.airframe.max_tilt, "rad")},
            {"max horizontal speed", number(params.airframe.max_horizontal_speed, "m/s")},
            {"body height", number(params.eye_bot_height, "m")}};
  }
  if (category == "sensor" && name == "footbot_proximity") {
    return {{"sensors", number(params.proximity.count)},
            {"range", number(params.proximity.range, "m beyond the body")},
            {"height", number(params.proximity.height, "m")},
            {"first sensor", number(params.proximity.first_angle * kDegrees, "deg")}};
  }
  if (category == "sensor" && name == "footbot_motor_ground") {
    std::vector<std::pair<std::string, std::string>> out;
    for (std::size_t i = 0; i < params.ground_sensor.positions.size(); ++i) {
      const auto& p = params.ground_sensor.positions[i];
      out.emplace_back("sensor " + std::to_string(i), "(" + number(p.x()) + ", " + number(p.y()) + ") m, robot frame");
    }
    return out;
  }
  if (category == "sensor" && name == "colored_blob_omnidirectional_camera") {
    return {{"camera elevation", number(params.camera_elevation, "m")},
            {"max blobs", number(static_cast<double>(kMaxBlobs))}};
  }
  if (category == "actuator" && name == "leds") {
    return {{"leds", "12"},
            {"ring radius", number(params.led_ring.radius, "m")},
            {"ring elevation", number(params.led_ring.elevation, "m")},
            {"led 0 at", number(params.led_ring.first_angle * kDegrees, "deg")},
            {"spacing", number(params.led_ring.spacing * kDegrees, "deg")}};
  }
  if (category == "sensor" && name == "range_and_bearing") {
    return {{"foot-bot ring height", number(params.foot_bot_rab_height, "m")}};
  }
  return {};
}

std::string list_known(const WorldParams& params) {
  std::string out;
  std::string category;
  for (const scenario::ElementInfo& element : scenario::scenario_catalog()) {
    if (element.category != category) {
      category = element.category;
      const std::string plural = category == "entity" ? "entities" : category == "medium" ? "media" : category + "s";
      out += (out.empty() ? "" : "\n") + plural + ":\n";
    }
    out += "  " + element.name + "  (in " + element.where + ")\n";
    if (!element.doc.empty()) out += "    " + element.doc + "\n";
    for (const scenario::AttributeInfo& a : element.attributes) {
      out += "    " + a.name + "=" + (a.default_value.empty() ? "(required)" : a.default_value) + "  " + a.allowed;
      if (!a.doc.empty()) out += "; " + a.doc;
      out += "\n";
    }
    for (const auto& [name, value] : model_parameters(element.category, element.name, params)) {
      out += "    model: " + name + " " + value + "\n";
    }
  }
  return out;
}

}  // namespace swarm::world
