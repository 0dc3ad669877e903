#include "scenario/catalog.hpp"

#include "scenario/limits.hpp"
#include "scenario/scenario.hpp"

namespace swarm::scenario {
namespace {

using detail::format_number;

std::string text(double value) { return format_number(value); }
std::string text(bool value) { return value ? "true" : "false"; }
std::string text(const Color& c) {
  for (const std::string& name : color_names()) {
    if (color_from_name(name) == c) return name;
  }
  return std::to_string(c.r) + "," + std::to_string(c.g) + "," + std::to_string(c.b);
}

std::string color_allowed() {
  std::string names;
  for (const std::string& n : color_names()) names += (names.empty() ? "" : ", ") + n;
  return "a colour name (" + names + ") or \"r,g,b\" with integers in [0, 255]";
}

std::vector<ElementInfo> build() {
  std::vector<ElementInfo> out;
  const RobotDef robot;
  const std::vector<AttributeInfo> robot_attributes = {
      {"id", "", "[A-Za-z0-9_]{1,15}, unique", "robot id, a DDS topic segment and a poses.csv field"},
      {"rab_range", text(robot.rab_range), detail::kRabRange.describe() + " m", "range of its range-and-bearing emitter"}};
  for (const char* kind : detail::kRobotKinds) {
    out.push_back({"robot", kind, "<arena>, or <arena><distribute><entity>",
                   std::string(kind) + ", with <body position=\"x,y,z\" orientation=\"yaw,0,0\"/> and "
                                       "<controller config=\"ID\"/>",
                   robot_attributes});
  }

  out.push_back({"entity", "box", "<arena>", "static box (walls are boxes), <body position=\"x,y,z\" orientation=\"yaw,0,0\"/>",
                 {{"id", "", "[A-Za-z0-9_.-]{1,63}, unique", ""},
                  {"size", "", "x,y,z each " + detail::kBoxSize.describe() + " m", ""},
                  {"movable", "false", "false", ""}}});
  out.push_back({"entity", "cylinder", "<arena>",
                 "static cylinder, a Box2D static body seen by proximity and occluding range-and-bearing and the "
                 "camera; <body position=\"x,y,z\"/>",
                 {{"id", "", "[A-Za-z0-9_.-]{1,63}, unique", ""},
                  {"radius", "", detail::kCylinderSize.describe() + " m", ""},
                  {"height", "", detail::kCylinderSize.describe() + " m", ""},
                  {"movable", "false", "false", ""}}});
  const FloorDef floor;
  out.push_back({"entity", "floor", "<arena>",
                 "what the ground sensors read: a colour with markers painted over it in file order: "
                 "<circle center=\"x,y\" radius=\"r\" color=\"..\"/>, <rectangle center=\"x,y\" size=\"x,y\" "
                 "orientation=\"deg\" color=\"..\"/>, <line from=\"x,y\" to=\"x,y\" width=\"w\" color=\"..\"/> "
                 "(sizes " + detail::kMarkerSize.describe() + " m)",
                 {{"id", "floor", "any", ""},
                  {"color", text(floor.color), color_allowed(), "colour where no marker lies"},
                  {"source", "markers", "markers", ""}}});
  const detail::IntRange quantity = detail::kQuantity;
  out.push_back({"entity", "distribute", "<arena>",
                 "<position>/<orientation method=\"uniform|gaussian|constant\" ...> and one <entity> with a robot "
                 "template",
                 {{"entity/quantity", "", quantity.describe(), ""},
                  {"entity/max_trials", std::to_string(detail::kDefaultMaxTrials), detail::kMaxTrials.describe(), ""},
                  {"entity/base_num", "0", detail::kBaseNum.describe(), ""}}});

  const ControllerDef controller;
  for (const char* sensor : detail::kSensors) {
    ElementInfo info{"sensor", sensor, "<controllers><NAME><sensors>", "", {}};
    const std::string name = sensor;
    if (name == "footbot_motor_ground") {
      info.doc = "4 foot-bot motor ground sensors: floor brightness in [0, 1] under each";
      info.attributes = {{"noise_level", text(controller.ground.noise_level), detail::kUnitInterval.describe(),
                          "uniform noise in [-noise_level, noise_level], then clamped to [0, 1]"}};
    } else if (name == "colored_blob_omnidirectional_camera") {
      info.doc = "blobs (colour, distance, angle) of other foot-bots' lit LEDs; off unless listed";
      info.attributes = {
          {"range", text(controller.camera.range), detail::kCameraRange.describe() + " m", "horizontal range"},
          {"check_occlusions", text(controller.camera.check_occlusions), "true or false",
           "bodies, boxes and cylinders hide LEDs behind them"}};
    } else if (name == "positioning") {
      info.doc = "pose in the world frame";
    } else if (name == "footbot_proximity") {
      info.doc = "IR proximity ring";
    } else if (name == "range_and_bearing") {
      info.doc = "range, bearings and payload of neighbours' messages";
    } else if (name == "eyebot_altitude") {
      info.doc = "eye-bot altitude above the floor";
    }
    out.push_back(std::move(info));
  }
  for (const char* actuator : detail::kActuators) {
    ElementInfo info{"actuator", actuator, "<controllers><NAME><actuators>", "", {}};
    const std::string name = actuator;
    if (name == "differential_steering") info.doc = "foot-bot wheel speeds";
    if (name == "range_and_bearing") info.doc = "payload to emit";
    if (name == "leds") info.doc = "12 RGB LEDs, seen by cameras and written to leds.csv";
    if (name == "quadrotor_position") info.doc = "eye-bot position setpoint";
    if (name == "quadrotor_speed") info.doc = "eye-bot velocity setpoint";
    out.push_back(std::move(info));
  }
  const RabMediumDef rab;
  static_assert(sizeof(detail::kMedia) / sizeof(detail::kMedia[0]) == 1, "describe every medium below");
  out.push_back({"medium", detail::kMedia[0], "<media>", "the range-and-bearing medium, as ARGoS's",
                 {{"id", "", "any", ""},
                  {"check_occlusions", text(rab.check_occlusions), "true or false", ""},
                  {"noise_std_dev", text(rab.noise_std_dev), detail::kUnitInterval.describe() + " m", ""},
                  {"packet_drop_prob", text(rab.packet_drop_prob), detail::kUnitInterval.describe(), ""}}});
  return out;
}

}  // namespace

const std::vector<ElementInfo>& scenario_catalog() {
  static const std::vector<ElementInfo> catalog = build();
  return catalog;
}

}  // namespace swarm::scenario
