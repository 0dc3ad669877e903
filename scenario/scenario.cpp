// The scenario loader: reads an ARGoS-style .argos file, validates every value once, and resolves `distribute`
// from the seed. Reading is done section by section into the Scenario (the model); robots are checked for ids
// and controller references, then placed: fixed robots first, then each <distribute> in file order.
#include "scenario/scenario.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string_view>
#include <system_error>
#include <unordered_set>
#include <variant>

#include "scenario/limits.hpp"
#include "scenario/placement.hpp"
#include "scenario/xml_reader.hpp"

namespace swarm::scenario {

const char* to_string(RobotKind kind) {
  switch (kind) {
    case RobotKind::FootBot: return "foot-bot";
    case RobotKind::EyeBot: return "eye-bot";
  }
  return "unknown";
}

const char* to_string(TimeMode mode) {
  switch (mode) {
    case TimeMode::Lockstep: return "lockstep";
    case TimeMode::Realtime: return "realtime";
  }
  return "unknown";
}

std::optional<RobotKind> robot_kind_from_string(const std::string& name) {
  if (name == "foot-bot") return RobotKind::FootBot;
  if (name == "eye-bot") return RobotKind::EyeBot;
  return std::nullopt;
}

std::optional<TimeMode> time_mode_from_string(const std::string& name) {
  if (name == "lockstep") return TimeMode::Lockstep;
  if (name == "realtime") return TimeMode::Realtime;
  return std::nullopt;
}

const char* to_string(FaultAction action) {
  switch (action) {
    case FaultAction::Kill: return "kill";
    case FaultAction::Stop: return "stop";
    case FaultAction::Continue: return "cont";
    case FaultAction::Restart: return "restart";
  }
  return "?";
}

std::optional<FaultAction> fault_action_from_string(const std::string& name) {
  if (name == "kill") return FaultAction::Kill;
  if (name == "stop") return FaultAction::Stop;
  if (name == "cont") return FaultAction::Continue;
  if (name == "restart") return FaultAction::Restart;
  return std::nullopt;
}

std::uint64_t fault_tick(double time, int ticks_per_second) {
  const double ticks = time * ticks_per_second;
  if (!(ticks > 0)) return 0;
  return static_cast<std::uint64_t>(std::ceil(ticks - 1e-6));
}

namespace {
// ARGoS's CColor constants; the grey levels are round(255 k / 10).
const std::vector<std::pair<std::string, Color>>& named_colors() {
  static const std::vector<std::pair<std::string, Color>> colors = {
      {"black", {0, 0, 0}},        {"white", {255, 255, 255}}, {"red", {255, 0, 0}},       {"green", {0, 255, 0}},
      {"blue", {0, 0, 255}},       {"yellow", {255, 255, 0}},  {"magenta", {255, 0, 255}}, {"cyan", {0, 255, 255}},
      {"orange", {255, 140, 0}},   {"brown", {165, 42, 42}},   {"purple", {160, 32, 240}}, {"gray10", {26, 26, 26}},
      {"gray20", {51, 51, 51}},    {"gray30", {77, 77, 77}},   {"gray40", {102, 102, 102}}, {"gray50", {128, 128, 128}},
      {"gray60", {153, 153, 153}}, {"gray70", {179, 179, 179}}, {"gray80", {204, 204, 204}}, {"gray90", {230, 230, 230}}};
  return colors;
}
}  // namespace

std::optional<Color> color_from_name(const std::string& name) {
  for (const auto& [known, color] : named_colors()) {
    if (known == name) return color;
  }
  return std::nullopt;
}

const std::vector<std::string>& color_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : named_colors()) out.push_back(entry.first);
    return out;
  }();
  return names;
}

const ControllerDef* Scenario::find_controller(const std::string& id) const {
  for (const ControllerDef& controller : controllers) {
    if (controller.id == id) return &controller;
  }
  return nullptr;
}

const RobotDef* Scenario::find_robot(const std::string& id) const {
  for (const RobotDef& robot : robots) {
    if (robot.id == id) return &robot;
  }
  return nullptr;
}

namespace {

using detail::format_number;
using detail::IntRange;
using detail::Obstruction;
using detail::Occupancy;
using detail::quoted;
using detail::Reader;
using detail::RealRange;
using detail::Vector3Distribution;
using detail::XMLElement;
// The loader's table (limits.hpp).
using detail::kActuators;
using detail::kArenaSize;
using detail::kBaseNum;
using detail::kBoxSize;
using detail::kCameraRange;
using detail::kCylinderSize;
using detail::kFloorMarkers;
using detail::kIterations;
using detail::kLength;
using detail::kLogEvery;
using detail::kMarkerSize;
using detail::kMaxRobots;
using detail::kMaxTrials;
using detail::kQuantity;
using detail::kRabRange;
using detail::kReadingSpread;
using detail::kSeed;
using detail::kSensors;
using detail::kThreads;
using detail::kTicksPerSecond;
using detail::kTimeout;
using detail::kUnitInterval;

// Hostile-input limits: a scenario is a few kB; these only stop a mistaken or malicious file from exhausting
// memory or time before it is rejected.
constexpr std::size_t kMaxFileBytes = 16u << 20;
constexpr std::size_t kMaxBoxes = 1000;
constexpr std::size_t kMaxControllers = 1000;  // each new id is compared with the earlier ones
constexpr std::size_t kMaxAttributes = 100;    // per element; see RawTextCheck
constexpr std::size_t kMaxParamValueLength = 1024;
constexpr std::size_t kMaxRobotIdLength = 15;
constexpr std::size_t kMaxOtherIdLength = 63;

// Farthest a gaussian draw lands from its mean, in standard deviations: PlacementRng::gaussian() draws
// u1 >= 2^-53, so sqrt(-2 ln u1) <= 8.58. A distribution whose reach overflows a double could draw an infinite
// pose (and an infinite yaw in degrees becomes a NaN in radians).
constexpr double kGaussianReach = 9;

constexpr const char* kRobotIdRule = "[A-Za-z0-9_]{1,15}, unique among all robots";
bool is_id_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

bool valid_identifier(const std::string& id, std::size_t max_length) {
  if (id.empty() || id.size() > max_length) return false;
  for (char c : id) {
    if (!is_id_char(c)) return false;
  }
  return true;
}

bool valid_robot_id(const std::string& id) {
  return valid_identifier(id, kMaxRobotIdLength);
}

// Controller and box ids are not topic segments, so '-' and '.' are fine there, as in ARGoS files.
bool valid_other_id(const std::string& id) {
  if (id.empty() || id.size() > kMaxOtherIdLength) return false;
  for (char c : id) {
    if (!is_id_char(c) && c != '-' && c != '.') return false;
  }
  return true;
}

template <std::size_t N>
std::string join(const char* const (&names)[N]) {
  std::string out;
  for (const char* name : names) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

template <std::size_t N>
bool listed(const char* const (&names)[N], const std::string& name) {
  for (const char* candidate : names) {
    if (name == candidate) return true;
  }
  return false;
}

std::string format_vector(const Eigen::Vector3d& v) {
  return "(" + format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) + ")";
}

// A robot as the file writes it: a fixed <foot-bot>/<eye-bot>, or the template inside a <distribute>.
struct RobotSite {
  RobotDef def;
  const XMLElement* element = nullptr;     // <foot-bot> or <eye-bot>
  const XMLElement* controller = nullptr;  // its <controller config=".."/>
};

struct FixedRobot {
  RobotSite site;
  const XMLElement* body = nullptr;
};

struct Distribution {
  RobotSite site;  // the template: id is the base of the generated ids
  const XMLElement* entity = nullptr;
  Vector3Distribution position;
  Vector3Distribution orientation;  // degrees
  std::uint64_t quantity = 0;
  std::uint64_t max_trials = detail::kDefaultMaxTrials;
  std::uint64_t base_num = 0;      // ARGoS's first index
  std::vector<std::string> ids;    // generated: base id + (base_num + i)
};

using ArenaEntry = std::variant<FixedRobot, Distribution>;

class Loader {
 public:
  Loader(const Reader& reader, const LoadOptions& options) : reader_(reader), options_(options) {}

  Scenario load(const XMLElement& root) {
    scenario_.file = reader_.file();
    reader_.allow_attributes(root, {});
    reader_.allow_children(
        root, {"framework", "controllers", "arena", "physics_engines", "media", "visualization", "cosimulation"});
    read_framework(reader_.required_child(root, "framework"));
    read_controllers(reader_.required_child(root, "controllers"));
    read_arena(reader_.required_child(root, "arena"));
    if (const XMLElement* physics = reader_.optional_child(root, "physics_engines")) read_physics(*physics);
    if (const XMLElement* media = reader_.optional_child(root, "media")) read_media(*media);
    reader_.optional_child(root, "visualization");  // ARGoS files have one; it means nothing here
    if (const XMLElement* cosim = reader_.optional_child(root, "cosimulation")) read_cosimulation(*cosim);

    check_ids();
    check_controller_references();
    place_robots();
    resolve_faults();
    resolve_network();
    return std::move(scenario_);
  }

 private:
  // <framework><system threads=".."/><experiment length=".." ticks_per_second=".." random_seed=".."/>
  void read_framework(const XMLElement& framework) {
    reader_.allow_attributes(framework, {});
    reader_.allow_children(framework, {"system", "experiment"});
    if (const XMLElement* system = reader_.optional_child(framework, "system")) {
      reader_.allow_attributes(*system, {"threads"});
      reader_.allow_no_children(*system);
      reader_.integer(*system, "threads", kThreads, 0);  // accepted for ARGoS files; processes are our threads
    }
    const XMLElement& experiment = reader_.required_child(framework, "experiment");
    reader_.allow_attributes(experiment, {"length", "ticks_per_second", "random_seed"});
    reader_.allow_no_children(experiment);
    ExperimentDef& def = scenario_.experiment;
    def.length = reader_.real(experiment, "length", kLength, def.length);
    def.ticks_per_second = static_cast<int>(reader_.integer(experiment, "ticks_per_second", kTicksPerSecond,
                                                            static_cast<std::uint64_t>(def.ticks_per_second)));
    // Unlike ARGoS, 0 is an ordinary seed rather than "seed from the clock": every run stays reproducible.
    def.random_seed = reader_.integer(experiment, "random_seed", kSeed, def.random_seed);
    if (options_.seed) def.random_seed = *options_.seed;
  }

  // <controllers><NAME id=".." library=".."><params/><sensors/><actuators/></NAME>...</controllers>
  void read_controllers(const XMLElement& controllers) {
    reader_.allow_attributes(controllers, {});
    for (const XMLElement* element = controllers.FirstChildElement(); element != nullptr;
         element = element->NextSiblingElement()) {
      if (scenario_.controllers.size() == kMaxControllers) {
        reader_.fail(*element, "too many controllers", "at most " + std::to_string(kMaxControllers));
      }
      ControllerDef def;
      def.name = element->Name();
      // An XML name may hold '-', '.' or ':'; a registered controller name is snake_case.
      if (!valid_identifier(def.name, kMaxOtherIdLength)) {
        reader_.fail(*element, "invalid controller name " + quoted(def.name),
                     "[A-Za-z0-9_]{1,63}, a name listed by swarm_agent --list");
      }
      reader_.allow_attributes(*element, {"id", "library"});  // library: ARGoS's plugin, accepted and ignored
      def.id = reader_.required_text(*element, "id", "a unique controller id");
      if (!valid_other_id(def.id)) {
        reader_.fail_attribute(*element, "id", "invalid controller id " + quoted(def.id), "[A-Za-z0-9_.-]{1,63}");
      }
      if (const ControllerDef* other = scenario_.find_controller(def.id)) {
        reader_.fail_attribute(*element, "id", "duplicate controller id " + quoted(def.id),
                               "already used by <" + other->name + ">; controller ids must be unique");
      }
      reader_.allow_children(*element, {"params", "sensors", "actuators"});
      if (const XMLElement* params = reader_.optional_child(*element, "params")) {
        reader_.allow_no_children(*params);  // flat key="value" pairs, validated by the controller registry
        for (const tinyxml2::XMLAttribute* a = params->FirstAttribute(); a != nullptr; a = a->Next()) {
          check_param_value(*params, *a);
          def.params[a->Name()] = a->Value();
        }
      }
      if (const XMLElement* sensors = reader_.optional_child(*element, "sensors")) {
        def.sensors = read_devices(*sensors, kSensors);
        read_sensor_params(*sensors, def);
      }
      if (const XMLElement* actuators = reader_.optional_child(*element, "actuators")) {
        def.actuators = read_devices(*actuators, kActuators);
      }
      scenario_.controllers.push_back(std::move(def));
    }
    if (scenario_.controllers.empty()) {
      reader_.fail(controllers, "no controller defined",
                   "at least one, e.g. <spring_damper_line id=\"sdl\"><params .../></spring_damper_line>");
    }
  }

  // Parameter values travel verbatim to the controller registry's messages and to each agent's command line
  // (--param name=value), so they must be one line there, and short enough for an argv entry.
  void check_param_value(const XMLElement& params, const tinyxml2::XMLAttribute& attribute) const {
    const std::string_view value = attribute.Value();
    if (value.size() > kMaxParamValueLength) {
      reader_.fail_attribute(params, attribute.Name(),
                             "value of " + std::to_string(value.size()) + " characters " + quoted(value),
                             "at most " + std::to_string(kMaxParamValueLength) + " characters");
    }
    for (const char c : value) {
      const auto byte = static_cast<unsigned char>(c);
      if ((byte < 0x20 && c != '\t') || byte == 0x7F) {
        reader_.fail_attribute(params, attribute.Name(), "control character in the value " + quoted(value),
                               "a value on one line, e.g. k=\"7\"");
      }
    }
  }

  // Device elements take any attributes (implementation="default", show_rays="true"...) and no children.
  template <std::size_t N>
  std::vector<std::string> read_devices(const XMLElement& list, const char* const (&known)[N]) {
    reader_.allow_attributes(list, {});
    std::vector<std::string> names;
    for (const XMLElement* device = list.FirstChildElement(); device != nullptr;
         device = device->NextSiblingElement()) {
      const std::string name = device->Name();
      if (!listed(known, name)) {
        reader_.fail(*device, "unknown device " + quoted(name) + " in <" + list.Name() + ">", "one of: " + join(known));
      }
      for (const std::string& seen : names) {
        if (seen == name) reader_.fail(*device, "duplicate device " + quoted(name), "each device at most once");
      }
      reader_.allow_no_children(*device);
      names.push_back(name);
    }
    return names;
  }

  // The devices whose simulation depends on their attributes; the other devices accept any (implementation=..).
  void read_sensor_params(const XMLElement& sensors, ControllerDef& def) {
    if (const XMLElement* ground = sensors.FirstChildElement("footbot_motor_ground")) {
      reader_.allow_attributes(*ground, {"implementation", "noise_level"});
      def.ground.noise_level = reader_.real(*ground, "noise_level", kUnitInterval, def.ground.noise_level);
    }
    if (const XMLElement* camera = sensors.FirstChildElement("colored_blob_omnidirectional_camera")) {
      reader_.allow_attributes(*camera, {"implementation", "medium", "show_rays", "range", "check_occlusions"});
      def.camera.enabled = true;
      def.camera.range = reader_.real(*camera, "range", kCameraRange, def.camera.range);
      def.camera.check_occlusions = reader_.boolean(*camera, "check_occlusions", def.camera.check_occlusions);
    }
  }

  // "name" or "r,g,b" (see Color).
  Color read_color(const XMLElement& element, const char* name, Color fallback) {
    const char* text = element.Attribute(name);
    if (text == nullptr) return fallback;
    const std::string value = text;
    if (const auto named = color_from_name(value)) return *named;
    const std::string allowed = "a colour name (" + [] {
      std::string names;
      for (const std::string& n : color_names()) names += (names.empty() ? "" : ", ") + n;
      return names;
    }() + ") or \"r,g,b\" with integers in [0, 255]";
    Color color;
    std::uint8_t* channels[3] = {&color.r, &color.g, &color.b};
    std::size_t begin = 0;
    for (int c = 0; c < 3; ++c) {
      const std::size_t comma = value.find(',', begin);
      if ((c < 2) == (comma == std::string::npos)) {
        reader_.fail_attribute(element, name, "unknown colour " + quoted(value), allowed);
      }
      const std::string part = value.substr(begin, c < 2 ? comma - begin : std::string::npos);
      std::uint64_t channel = 0;
      if (detail::parse_unsigned(part, channel) || channel > 255) {
        reader_.fail_attribute(element, name, "unknown colour " + quoted(value), allowed);
      }
      *channels[c] = static_cast<std::uint8_t>(channel);
      begin = comma + 1;
    }
    return color;
  }

  // "x,y": two finite numbers.
  Eigen::Vector2d required_vector2(const XMLElement& element, const char* name, const char* labels) {
    const std::string text = reader_.required_text(element, name, std::string("2 comma-separated numbers ") + labels);
    const std::size_t comma = text.find(',');
    double x = 0, y = 0;
    if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos ||
        detail::parse_real(std::string_view(text).substr(0, comma), x) ||
        detail::parse_real(std::string_view(text).substr(comma + 1), y)) {
      reader_.fail_attribute(element, name, quoted(text) + " is not 2 finite numbers",
                             std::string("2 comma-separated numbers ") + labels);
    }
    return {x, y};
  }

  // <floor id=".." color=".."> <circle/> <rectangle/> <line/> ... </floor>. ARGoS's floor takes an image or a
  // loop function (source="image|loop_functions", pixels_per_meter); this one is described in the file itself:
  // source may only say "markers", pixels_per_meter is accepted and means nothing (the markers are exact).
  void read_floor(const XMLElement& element) {
    reader_.allow_attributes(element, {"id", "color", "source", "pixels_per_meter"});
    if (const char* source = element.Attribute("source")) {
      if (std::string(source) != "markers") {
        reader_.fail_attribute(element, "source", "floor source " + quoted(source) + " is not supported",
                               "\"markers\" (the default): a colour and <circle>, <rectangle>, <line> markers");
      }
    }
    FloorDef& floor = scenario_.arena.floor;
    floor.color = read_color(element, "color", floor.color);
    for (const XMLElement* marker = element.FirstChildElement(); marker != nullptr;
         marker = marker->NextSiblingElement()) {
      if (floor.markers.size() == kMaxBoxes) {
        reader_.fail(*marker, "too many floor markers", "at most " + std::to_string(kMaxBoxes));
      }
      const std::string name = marker->Name();
      reader_.allow_no_children(*marker);
      FloorMarkerDef def;
      if (name == "circle") {
        reader_.allow_attributes(*marker, {"center", "radius", "color"});
        def.shape = FloorMarkerDef::Shape::Circle;
        def.center = required_vector2(*marker, "center", "x,y");
        def.radius = reader_.required_real(*marker, "radius", kMarkerSize);
      } else if (name == "rectangle") {
        reader_.allow_attributes(*marker, {"center", "size", "orientation", "color"});
        def.shape = FloorMarkerDef::Shape::Rectangle;
        def.center = required_vector2(*marker, "center", "x,y");
        def.size = required_vector2(*marker, "size", "x,y");
        if (!kMarkerSize.contains(def.size.x()) || !kMarkerSize.contains(def.size.y())) {
          reader_.fail_attribute(*marker, "size", quoted(marker->Attribute("size")) + " is out of range",
                                 "each of x,y " + kMarkerSize.describe() + " m");
        }
        def.yaw = detail::yaw_from_degrees(reader_.real(*marker, "orientation", RealRange{-1e6, 1e6}, 0.0));
      } else if (name == "line") {
        reader_.allow_attributes(*marker, {"from", "to", "width", "color"});
        def.shape = FloorMarkerDef::Shape::Line;
        def.from = required_vector2(*marker, "from", "x,y");
        def.to = required_vector2(*marker, "to", "x,y");
        def.width = reader_.required_real(*marker, "width", kMarkerSize);
        if (def.from == def.to) {
          reader_.fail_attribute(*marker, "to", "a line from " + quoted(marker->Attribute("from")) + " to itself",
                                 "to different from from");
        }
      } else {
        reader_.fail(*marker, "unknown floor marker " + quoted(name) + " in <floor>", "one of: " + join(kFloorMarkers));
      }
      if (marker->Attribute("color") == nullptr) {
        reader_.fail_attribute(*marker, "color", "missing colour", "a colour name or \"r,g,b\"");
      }
      def.color = read_color(*marker, "color", def.color);
      floor.markers.push_back(def);
    }
  }

  // <cylinder id=".." radius=".." height=".." movable="false"><body position="x,y,z"/></cylinder>
  CylinderDef read_cylinder(const XMLElement& element) {
    reader_.allow_attributes(element, {"id", "radius", "height", "movable"});
    reader_.allow_children(element, {"body"});
    CylinderDef cylinder;
    cylinder.id = reader_.required_text(element, "id", "a unique entity id");
    if (!valid_other_id(cylinder.id)) {
      reader_.fail_attribute(element, "id", "invalid cylinder id " + quoted(cylinder.id), "[A-Za-z0-9_.-]{1,63}");
    }
    cylinder.radius = reader_.required_real(element, "radius", kCylinderSize);
    cylinder.height = reader_.required_real(element, "height", kCylinderSize);
    if (reader_.boolean(element, "movable", false)) {
      reader_.fail_attribute(element, "movable", "movable cylinders are not supported", "false: cylinders are static");
    }
    const XMLElement& body = reader_.required_child(element, "body");
    reader_.allow_attributes(body, {"position", "orientation"});
    reader_.allow_no_children(body);
    cylinder.position = reader_.required_vector3(body, "position", "x,y,z");
    read_yaw(body, "cylinder");  // a cylinder looks the same at any yaw; pitch and roll are still refused
    return cylinder;
  }

  // <arena size="x,y,z" center="x,y,z"> boxes, robots and distributes </arena>
  void read_arena(const XMLElement& arena) {
    reader_.allow_attributes(arena, {"size", "center"});
    ArenaDef& def = scenario_.arena;
    def.size = reader_.required_vector3(arena, "size", "x,y,z");
    for (int i = 0; i < 3; ++i) {
      if (!kArenaSize.contains(def.size[i])) {
        reader_.fail_attribute(arena, "size", quoted(arena.Attribute("size")) + " is out of range",
                               "each of x,y,z " + kArenaSize.describe() + " m");
      }
    }
    def.center = reader_.optional_vector3(arena, "center", "x,y,z").value_or(def.center);

    std::uint64_t robot_count = 0;
    bool floor_seen = false;
    for (const XMLElement* entity = arena.FirstChildElement(); entity != nullptr;
         entity = entity->NextSiblingElement()) {
      const std::string name = entity->Name();
      if (name == "box") {
        if (def.boxes.size() == kMaxBoxes) {
          reader_.fail(*entity, "too many boxes", "at most " + std::to_string(kMaxBoxes) + " per arena");
        }
        def.boxes.push_back(read_box(*entity));
        id_claims_.push_back({def.boxes.back().id, entity, "entity"});
      } else if (name == "cylinder") {
        if (def.cylinders.size() == kMaxBoxes) {
          reader_.fail(*entity, "too many cylinders", "at most " + std::to_string(kMaxBoxes) + " per arena");
        }
        def.cylinders.push_back(read_cylinder(*entity));
        id_claims_.push_back({def.cylinders.back().id, entity, "entity"});
      } else if (name == "floor") {
        if (floor_seen) reader_.fail(*entity, "a second <floor>", "at most one <floor> per arena");
        floor_seen = true;
        read_floor(*entity);
      } else if (robot_kind_from_string(name)) {
        count_robots(*entity, nullptr, robot_count, 1);
        entries_.push_back(read_fixed_robot(*entity));
        id_claims_.push_back({site_of(entries_.back()).def.id, entity, "robot"});
      } else if (name == "distribute") {
        Distribution distribution = read_distribute(*entity);
        count_robots(*distribution.entity, "quantity", robot_count, distribution.quantity);
        generate_ids(distribution);
        for (const std::string& id : distribution.ids) id_claims_.push_back({id, distribution.site.element, "robot"});
        entries_.push_back(std::move(distribution));
      } else {
        reader_.fail(*entity, "unknown entity " + quoted(name) + " in <arena>",
                     "one of: foot-bot, eye-bot, box, cylinder, floor, distribute");
      }
    }
    if (entries_.empty()) {
      reader_.fail(arena, "no robot in the arena", "at least one <foot-bot>, <eye-bot> or <distribute>");
    }
  }

  void count_robots(const XMLElement& element, const char* attribute, std::uint64_t& count, std::uint64_t more) {
    count += more;
    if (count > kMaxRobots) {
      reader_.fail_attribute(element, attribute, "too many robots: " + std::to_string(count) + " so far",
                             "at most " + std::to_string(kMaxRobots) + " robots per scenario");
    }
  }

  // <box id=".." size="x,y,z" movable="false"><body position="x,y,z" orientation="yaw,pitch,roll"/></box>
  BoxDef read_box(const XMLElement& element) {
    reader_.allow_attributes(element, {"id", "size", "movable"});
    reader_.allow_children(element, {"body"});
    BoxDef box;
    box.id = reader_.required_text(element, "id", "a unique entity id");
    if (!valid_other_id(box.id)) {
      reader_.fail_attribute(element, "id", "invalid box id " + quoted(box.id), "[A-Za-z0-9_.-]{1,63}");
    }
    box.size = reader_.required_vector3(element, "size", "x,y,z");
    for (int i = 0; i < 3; ++i) {
      if (!kBoxSize.contains(box.size[i])) {
        reader_.fail_attribute(element, "size", quoted(element.Attribute("size")) + " is out of range",
                               "each of x,y,z " + kBoxSize.describe() + " m");
      }
    }
    if (reader_.boolean(element, "movable", false)) {
      reader_.fail_attribute(element, "movable", "movable boxes are not supported", "false: boxes are static walls");
    }
    const XMLElement& body = reader_.required_child(element, "body");
    reader_.allow_attributes(body, {"position", "orientation"});
    reader_.allow_no_children(body);
    box.position = reader_.required_vector3(body, "position", "x,y,z");
    box.yaw = read_yaw(body, "box");
    return box;
  }

  // orientation="yaw,pitch,roll" in degrees, ARGoS's order; the model is planar, so pitch and roll are 0.
  double read_yaw(const XMLElement& body, const char* what) {
    const Eigen::Vector3d orientation =
        reader_.optional_vector3(body, "orientation", "yaw,pitch,roll").value_or(Eigen::Vector3d::Zero());
    if (orientation.y() != 0 || orientation.z() != 0) {
      reader_.fail_attribute(body, "orientation",
                             quoted(body.Attribute("orientation")) + ": a " + what + " cannot be pitched or rolled",
                             "\"yaw,0,0\" in degrees");
    }
    return detail::yaw_from_degrees(orientation.x());
  }

  // <foot-bot id=".." rab_range=".."> [<body .../>] <controller config=".."/> </foot-bot>, and the same for
  // <eye-bot>. Inside a <distribute> the pose comes from the distribution, so <body> must be absent.
  RobotSite read_robot(const XMLElement& element, bool in_distribute) {
    RobotSite site;
    site.element = &element;
    site.def.kind = *robot_kind_from_string(element.Name());
    reader_.allow_attributes(element, {"id", "rab_range"});
    reader_.allow_children(element, {"body", "controller"});
    site.def.id = reader_.required_text(element, "id", kRobotIdRule);
    if (!valid_robot_id(site.def.id)) {
      reader_.fail_attribute(element, "id", "invalid robot id " + quoted(site.def.id),
                             "[A-Za-z0-9_]{1,15}: it is a DDS topic segment and a CSV field");
    }
    site.def.rab_range = reader_.real(element, "rab_range", kRabRange, site.def.rab_range);
    site.controller = &reader_.required_child(element, "controller");
    reader_.allow_attributes(*site.controller, {"config"});
    reader_.allow_no_children(*site.controller);
    site.def.controller = reader_.required_text(*site.controller, "config", "the id of a controller in <controllers>");
    if (in_distribute) {
      if (const XMLElement* body = element.FirstChildElement("body")) {
        reader_.fail(*body, "a distributed robot takes its pose from the distribution",
                     "no <body> inside <distribute><entity>; use <position> and <orientation>");
      }
    }
    return site;
  }

  FixedRobot read_fixed_robot(const XMLElement& element) {
    FixedRobot robot;
    robot.site = read_robot(element, false);
    robot.body = &reader_.required_child(element, "body");
    const XMLElement& body = *robot.body;
    reader_.allow_attributes(body, {"position", "orientation"});
    reader_.allow_no_children(body);
    RobotDef& def = robot.site.def;
    def.position = reader_.required_vector3(body, "position", "x,y,z");
    if (def.kind == RobotKind::FootBot && def.position.z() != 0) {
      reader_.fail_attribute(body, "position", quoted(body.Attribute("position")) + ": a foot-bot stands on the floor",
                             "z = 0");
    }
    if (def.kind == RobotKind::EyeBot && def.position.z() < 0) {
      reader_.fail_attribute(body, "position",
                             quoted(body.Attribute("position")) + ": an eye-bot cannot start below the floor",
                             "z >= 0, 0 = landed");
    }
    def.yaw = read_yaw(body, to_string(def.kind));
    return robot;
  }

  // <distribute><position .../><orientation .../><entity quantity=".." max_trials=".." base_num="..">
  //   <foot-bot id="fb" ...><controller config=".."/></foot-bot></entity></distribute>
  Distribution read_distribute(const XMLElement& element) {
    reader_.allow_attributes(element, {});
    reader_.allow_children(element, {"position", "orientation", "entity"});
    Distribution distribution;
    const XMLElement& entity = reader_.required_child(element, "entity");
    distribution.entity = &entity;
    reader_.allow_attributes(entity, {"quantity", "max_trials", "base_num"});
    reader_.allow_children(entity, {"foot-bot", "eye-bot"});
    distribution.quantity = reader_.required_integer(entity, "quantity", kQuantity);
    distribution.max_trials = reader_.integer(entity, "max_trials", kMaxTrials, distribution.max_trials);
    distribution.base_num = reader_.integer(entity, "base_num", kBaseNum, distribution.base_num);
    const XMLElement* robot = entity.FirstChildElement();
    if (robot == nullptr || robot->NextSiblingElement() != nullptr) {
      reader_.fail(entity, robot == nullptr ? "no robot template" : "more than one robot template",
                   "exactly one <foot-bot> or <eye-bot> inside <entity>");
    }
    distribution.site = read_robot(*robot, true);
    const RobotKind kind = distribution.site.def.kind;

    const XMLElement& position = reader_.required_child(element, "position");
    distribution.position = read_distribution(position, "x,y,z");
    if (kind == RobotKind::FootBot && !always_zero(distribution.position, 2)) {
      reader_.fail(position, "foot-bots stand on the floor: the z component must always be 0",
                   "z of min/max, mean/std_dev or values = 0");
    }
    const XMLElement& orientation = reader_.required_child(element, "orientation");
    distribution.orientation = read_distribution(orientation, "yaw,pitch,roll");
    if (!always_zero(distribution.orientation, 1) || !always_zero(distribution.orientation, 2)) {
      reader_.fail(orientation, "robots cannot be pitched or rolled: pitch and roll must always be 0",
                   "degrees \"yaw,0,0\" in min/max, mean/std_dev or values");
    }
    return distribution;
  }

  static bool always_zero(const Vector3Distribution& d, int component) {
    return d.first[component] == 0 && (d.method == Vector3Distribution::Method::Constant || d.second[component] == 0);
  }

  // method="uniform" min max | "gaussian" mean std_dev | "constant" values
  Vector3Distribution read_distribution(const XMLElement& element, const char* labels) {
    reader_.allow_no_children(element);
    const std::string method = reader_.required_text(element, "method", "uniform, gaussian or constant");
    Vector3Distribution d;
    if (method == "uniform") {
      reader_.allow_attributes(element, {"method", "min", "max"});
      d.method = Vector3Distribution::Method::Uniform;
      d.first = reader_.required_vector3(element, "min", labels);
      d.second = reader_.required_vector3(element, "max", labels);
      for (int i = 0; i < 3; ++i) {
        if (d.second[i] < d.first[i]) {
          reader_.fail_attribute(element, "max",
                                 quoted(element.Attribute("max")) + " is below min " + quoted(element.Attribute("min")),
                                 "max >= min in every component");
        }
        // A draw is min + (max - min) u: with an infinite width it is infinite, and an infinite yaw becomes NaN.
        if (!std::isfinite(d.second[i] - d.first[i])) {
          reader_.fail_attribute(element, "max",
                                 quoted(element.Attribute("max")) + " - min " + quoted(element.Attribute("min")) +
                                     " overflows a double",
                                 "max - min a finite number in every component");
        }
      }
    } else if (method == "gaussian") {
      reader_.allow_attributes(element, {"method", "mean", "std_dev"});
      d.method = Vector3Distribution::Method::Gaussian;
      d.first = reader_.required_vector3(element, "mean", labels);
      d.second = reader_.required_vector3(element, "std_dev", labels);
      for (int i = 0; i < 3; ++i) {
        if (d.second[i] < 0) {
          reader_.fail_attribute(element, "std_dev", quoted(element.Attribute("std_dev")) + " has a negative component",
                                 "std_dev >= 0 in every component");
        }
        // Decided here from the values, not by the draws, so that no seed loads a file another seed refuses.
        if (!std::isfinite(std::abs(d.first[i]) + kGaussianReach * d.second[i])) {
          reader_.fail_attribute(element, "std_dev",
                                 quoted(element.Attribute("std_dev")) + " with mean " +
                                     quoted(element.Attribute("mean")) + ": draws would overflow a double",
                                 "|mean| + " + format_number(kGaussianReach) +
                                     " std_dev a finite number in every component");
        }
      }
    } else if (method == "constant") {
      reader_.allow_attributes(element, {"method", "values"});
      d.method = Vector3Distribution::Method::Constant;
      d.first = reader_.required_vector3(element, "values", labels);
    } else {
      reader_.fail_attribute(element, "method", "unknown distribution method " + quoted(method),
                             "uniform, gaussian or constant");
    }
    return d;
  }

  void generate_ids(Distribution& distribution) {
    for (std::uint64_t i = 0; i < distribution.quantity; ++i) {
      std::string id = distribution.site.def.id + std::to_string(distribution.base_num + i);
      if (!valid_robot_id(id)) {
        reader_.fail_attribute(
            *distribution.site.element, "id",
            "generated robot id " + quoted(id) + " is longer than " + std::to_string(kMaxRobotIdLength) + " characters",
            "base id + index must match [A-Za-z0-9_]{1,15}");
      }
      distribution.ids.push_back(std::move(id));
    }
  }

  // <physics_engines><dynamics2d id=".." iterations=".."/><pointmass3d id=".."/></physics_engines>
  void read_physics(const XMLElement& physics) {
    reader_.allow_attributes(physics, {});
    reader_.allow_children(physics, {"dynamics2d", "pointmass3d"});
    if (const XMLElement* dynamics = reader_.optional_child(physics, "dynamics2d")) {
      reader_.allow_attributes(*dynamics, {"id", "iterations"});
      reader_.allow_no_children(*dynamics);
      reader_.required_text(*dynamics, "id", "an engine id, e.g. \"dyn2d\"");
      scenario_.physics.iterations = static_cast<int>(reader_.integer(
          *dynamics, "iterations", kIterations, static_cast<std::uint64_t>(scenario_.physics.iterations)));
    }
    if (const XMLElement* pointmass = reader_.optional_child(physics, "pointmass3d")) {
      reader_.allow_attributes(*pointmass, {"id"});
      reader_.allow_no_children(*pointmass);
      reader_.required_text(*pointmass, "id", "an engine id, e.g. \"pm3d\"");
    }
  }

  // <media><range_and_bearing id=".." check_occlusions=".." noise_std_dev=".." packet_drop_prob=".."/></media>
  void read_media(const XMLElement& media) {
    reader_.allow_attributes(media, {});
    reader_.allow_children(media, {"range_and_bearing"});
    if (const XMLElement* rab = reader_.optional_child(media, "range_and_bearing")) {
      reader_.allow_attributes(*rab, {"id", "check_occlusions", "noise_std_dev", "packet_drop_prob"});
      reader_.allow_no_children(*rab);
      RabMediumDef& def = scenario_.rab;
      def.present = true;
      def.id = reader_.required_text(*rab, "id", "a medium id, e.g. \"rab\"");
      def.check_occlusions = reader_.boolean(*rab, "check_occlusions", def.check_occlusions);
      def.noise_std_dev = reader_.real(*rab, "noise_std_dev", kUnitInterval, def.noise_std_dev);
      def.packet_drop_prob = reader_.real(*rab, "packet_drop_prob", kUnitInterval, def.packet_drop_prob);
    }
  }

  // <cosimulation><time mode=".." tick_deadline=".." liveliness_timeout=".." reading_spread=".."/>
  //               <output log_every=".."/>
  void read_cosimulation(const XMLElement& cosim) {
    reader_.allow_attributes(cosim, {});
    reader_.allow_children(cosim, {"time", "output", "faults", "network"});
    if (const XMLElement* faults = reader_.optional_child(cosim, "faults")) faults_ = faults;
    if (const XMLElement* network = reader_.optional_child(cosim, "network")) network_ = network;
    CosimDef& def = scenario_.cosim;
    if (const XMLElement* time = reader_.optional_child(cosim, "time")) {
      reader_.allow_attributes(*time, {"mode", "tick_deadline", "liveliness_timeout", "reading_spread"});
      reader_.allow_no_children(*time);
      if (const char* mode = time->Attribute("mode")) {
        const auto parsed = time_mode_from_string(mode);
        if (!parsed) reader_.fail_attribute(*time, "mode", "unknown time mode " + quoted(mode), "lockstep or realtime");
        def.mode = *parsed;
      }
      def.tick_deadline = reader_.real(*time, "tick_deadline", kTimeout, def.tick_deadline);
      def.liveliness_timeout = reader_.real(*time, "liveliness_timeout", kTimeout, def.liveliness_timeout);
      def.reading_spread = reader_.real(*time, "reading_spread", kReadingSpread, def.reading_spread);
    }
    if (const XMLElement* output = reader_.optional_child(cosim, "output")) {
      reader_.allow_attributes(*output, {"log_every"});
      reader_.allow_no_children(*output);
      def.log_every =
          static_cast<int>(reader_.integer(*output, "log_every", kLogEvery, static_cast<std::uint64_t>(def.log_every)));
    }
  }

  // <network>: <link> entries applied in file order to the robots they name ("*" = all).
  void resolve_network() {
    if (network_ == nullptr) return;
    reader_.allow_attributes(*network_, {});
    reader_.allow_children(*network_, {"link"});
    static const RealRange kDelay{0, 10};
    static const RealRange kBandwidth{0, 1e9};
    for (const XMLElement* e = network_->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      reader_.allow_attributes(*e, {"robot", "direction", "latency", "jitter", "loss", "bandwidth", "reorder"});
      reader_.allow_no_children(*e);
      const std::string robot = reader_.required_text(*e, "robot", "a robot id or *");
      const char* direction_text = e->Attribute("direction");
      const std::string direction = direction_text != nullptr ? direction_text : "both";
      if (direction != "sensors" && direction != "commands" && direction != "both") {
        reader_.fail_attribute(*e, "direction", "unknown direction " + quoted(direction), "sensors, commands or both");
      }
      if (robot != "*" && scenario_.find_robot(robot) == nullptr) {
        reader_.fail_attribute(*e, "robot", "no robot " + quoted(robot), "the id of a robot in <arena>, or *");
      }
      LinkImpairmentDef link;
      link.latency = reader_.real(*e, "latency", kDelay, 0.0);
      link.jitter = reader_.real(*e, "jitter", kDelay, 0.0);
      link.loss = reader_.real(*e, "loss", kUnitInterval, 0.0);
      link.bandwidth = reader_.real(*e, "bandwidth", kBandwidth, 0.0);
      link.reorder = reader_.real(*e, "reorder", kUnitInterval, 0.0);
      for (RobotDef& r : scenario_.robots) {
        if (robot != "*" && r.id != robot) continue;
        if (direction != "commands") r.sensors_link = link;
        if (direction != "sensors") r.commands_link = link;
      }
    }
  }

  // <faults>: fixed <fault>s, and <chaos> processes expanded from the seed once the robots are known.
  void resolve_faults() {
    if (faults_ == nullptr) return;
    const XMLElement& faults = *faults_;
    reader_.allow_attributes(faults, {});
    reader_.allow_children(faults, {"fault", "chaos"});
    static const RealRange kFaultTime{0, 1e7};
    static const RealRange kRate{0, 1000, true, false};
    auto action_of = [&](const XMLElement& e) {
      const std::string name = reader_.required_text(e, "action", "kill, stop, cont or restart");
      const auto action = fault_action_from_string(name);
      if (!action) reader_.fail_attribute(e, "action", "unknown fault action " + quoted(name), "kill, stop, cont or restart");
      return *action;
    };
    // A separate stream from placement's: adding a fault never moves a robot.
    detail::PlacementRng rng(scenario_.experiment.random_seed ^ 0x6661756c74735eedULL);
    // Robot ids looked up once, not by a scan per fault (up to kMaxFaults of them).
    std::unordered_set<std::string> robot_ids;
    for (const RobotDef& robot : scenario_.robots) robot_ids.insert(robot.id);
    auto check_count = [&](const XMLElement& e, const char* attribute) {
      if (scenario_.faults.size() > kMaxFaults) {
        reader_.fail_attribute(e, attribute, "more than " + std::to_string(kMaxFaults) + " faults",
                               "at most " + std::to_string(kMaxFaults) + " <fault>s and chaos faults together: " +
                                   "a smaller rate or window, or fewer <fault>s");
      }
    };
    for (const XMLElement* e = faults.FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      reader_.allow_no_children(*e);
      if (std::string(e->Name()) == "fault") {
        reader_.allow_attributes(*e, {"time", "action", "robot"});
        FaultDef fault;
        fault.time = reader_.required_real(*e, "time", kFaultTime);
        fault.action = action_of(*e);
        fault.robot = reader_.required_text(*e, "robot", "a robot id");
        if (robot_ids.count(fault.robot) == 0) {
          reader_.fail_attribute(*e, "robot", "no robot " + quoted(fault.robot), "the id of a robot in <arena>");
        }
        scenario_.faults.push_back(fault);
        check_count(*e, "time");
        continue;
      }
      reader_.allow_attributes(*e, {"action", "rate", "start", "end", "restart_after"});
      const FaultAction action = action_of(*e);
      if (action != FaultAction::Kill && action != FaultAction::Stop) {
        reader_.fail_attribute(*e, "action", "chaos does " + quoted(to_string(action)), "kill or stop");
      }
      const double rate = reader_.required_real(*e, "rate", kRate);  // faults per simulated second
      const double start = reader_.real(*e, "start", kFaultTime, 0.0);
      const double end = reader_.required_real(*e, "end", kFaultTime);
      if (end <= start) reader_.fail_attribute(*e, "end", "end must be after start", "a time > start");
      const double restart_after = reader_.real(*e, "restart_after", kFaultTime, 0.0);  // 0: never
      // A Poisson process: exponential gaps of mean 1 / rate.
      for (double t = start - std::log(1.0 - rng.uniform01()) / rate; t < end;
           t -= std::log(1.0 - rng.uniform01()) / rate) {
        const auto index = static_cast<std::size_t>(rng.uniform01() * static_cast<double>(scenario_.robots.size()));
        const std::string& robot = scenario_.robots[std::min(index, scenario_.robots.size() - 1)].id;
        scenario_.faults.push_back({t, action, robot, true});
        if (restart_after > 0) {
          scenario_.faults.push_back({t + restart_after, action == FaultAction::Stop ? FaultAction::Continue
                                                                                      : FaultAction::Restart,
                                      robot, true});
        }
        check_count(*e, "rate");
      }
    }
    std::stable_sort(scenario_.faults.begin(), scenario_.faults.end(),
                     [](const FaultDef& a, const FaultDef& b) { return a.time < b.time; });
  }

  // Entity ids (robots, generated robots and boxes) are unique, as ARGoS requires; checked in file order.
  void check_ids() const {
    std::map<std::string, const XMLElement*> owners;
    for (const IdClaim& claim : id_claims_) {
      const auto [it, inserted] = owners.emplace(claim.id, claim.element);
      if (!inserted) {
        reader_.fail_attribute(*claim.element, "id", std::string("duplicate ") + claim.what + " id " + quoted(claim.id),
                               "already used by " + detail::element_path(*it->second) + "; ids must be unique");
      }
    }
  }

  static const RobotSite& site_of(const ArenaEntry& entry) {
    if (const auto* fixed = std::get_if<FixedRobot>(&entry)) return fixed->site;
    return std::get<Distribution>(entry).site;
  }

  void check_controller_references() {
    for (const ArenaEntry& entry : entries_) {
      const RobotSite& site = site_of(entry);
      if (scenario_.find_controller(site.def.controller) == nullptr) {
        std::string known;
        for (const ControllerDef& c : scenario_.controllers) known += (known.empty() ? "" : ", ") + c.id;
        reader_.fail_attribute(*site.controller, "config", "unknown controller " + quoted(site.def.controller),
                               "one of: " + known);
      }
    }
  }

  struct Problem {
    std::string problem;
    std::string allowed;
  };

  Problem describe(const Obstruction& obstruction, const Occupancy& occupancy, const RobotDef& robot) const {
    const ArenaDef& arena = scenario_.arena;
    const std::string radius = format_number(detail::body_radius(robot.kind));
    switch (obstruction.kind) {
      case Obstruction::Kind::None: break;
      case Obstruction::Kind::OutsideArena:
        return {"is outside the arena", "footprint inside the walls: |x - " + format_number(arena.center.x()) + "| + " +
                                            radius + " <= " + format_number(arena.size.x() / 2) + ", |y - " +
                                            format_number(arena.center.y()) + "| + " + radius +
                                            " <= " + format_number(arena.size.y() / 2) + ", z in [" +
                                            format_number(std::max(0.0, arena.center.z() - arena.size.z() / 2)) + ", " +
                                            format_number(arena.center.z() + arena.size.z() / 2) + "]"};
      case Obstruction::Kind::Box:
        return {"overlaps box " + quoted(arena.boxes[obstruction.index].id),
                "a robot's footprint must be clear of boxes"};
      case Obstruction::Kind::Cylinder:
        return {"overlaps cylinder " + quoted(arena.cylinders[obstruction.index].id),
                "a robot's footprint must be clear of cylinders"};
      case Obstruction::Kind::Robot: {
        const RobotDef& other = occupancy.placed(obstruction.index);
        return {"overlaps " + std::string(to_string(other.kind)) + " " + quoted(other.id) + " at " +
                    format_vector(other.position),
                std::string(to_string(robot.kind)) + " bodies of radius " + radius + " m must not overlap"};
      }
    }
    return {"is free", ""};
  }

  // Fixed robots first (they cannot move out of the way), then each <distribute> in file order, drawing
  // position then orientation for each robot until it fits, at most max_trials times. `robots` keeps file order.
  void place_robots() {
    Occupancy occupancy(scenario_.arena);
    for (const ArenaEntry& entry : entries_) {
      if (const auto* fixed = std::get_if<FixedRobot>(&entry)) {
        const RobotDef& robot = fixed->site.def;
        const Obstruction obstruction = occupancy.check(robot);
        if (obstruction.kind != Obstruction::Kind::None) {
          const Problem problem = describe(obstruction, occupancy, robot);
          reader_.fail_attribute(*fixed->body, "position",
                                 std::string(to_string(robot.kind)) + " " + quoted(robot.id) + " at " +
                                     format_vector(robot.position) + " " + problem.problem,
                                 problem.allowed);
        }
        occupancy.add(robot);
      }
    }

    detail::PlacementRng rng(scenario_.experiment.random_seed);
    std::vector<std::vector<RobotDef>> generated(entries_.size());
    std::uint64_t placement_work = 0;  // draws times (boxes + 1), against kMaxPlacementWork
    std::uint64_t placement_draws = 0;
    for (std::size_t e = 0; e < entries_.size(); ++e) {
      const auto* distribution = std::get_if<Distribution>(&entries_[e]);
      if (distribution == nullptr) continue;
      for (const std::string& id : distribution->ids) {
        RobotDef robot = distribution->site.def;
        robot.id = id;
        Obstruction last;
        for (std::uint64_t trial = 0; trial < distribution->max_trials; ++trial) {
          // Each draw is tested against every box: a file with many boxes and draws that seldom fit could keep
          // every process that loads it busy for hours, so the whole placement has a budget.
          placement_work += 1 + scenario_.arena.boxes.size() + scenario_.arena.cylinders.size();
          if (placement_work > kMaxPlacementWork) {
            reader_.fail_attribute(*distribution->entity, "quantity",
                                   "placement takes too long: budget of " + std::to_string(kMaxPlacementWork) +
                                       " box tests spent after " + std::to_string(placement_draws) + " draws among " +
                                       std::to_string(scenario_.arena.boxes.size()) + " boxes, before " +
                                       std::string(to_string(robot.kind)) + " " + quoted(id) + " found a free pose",
                                   "a distribution where most draws fit: widen it, lower quantity or max_trials, "
                                   "or use fewer boxes");
          }
          ++placement_draws;
          robot.position = distribution->position.sample(rng);
          robot.yaw = detail::yaw_from_degrees(distribution->orientation.sample(rng).x());
          last = occupancy.check(robot);
          if (last.kind == Obstruction::Kind::None) break;
        }
        if (last.kind != Obstruction::Kind::None) {
          reader_.fail_attribute(*distribution->entity, "max_trials",
                                 "cannot place " + std::string(to_string(robot.kind)) + " " + quoted(id) +
                                     " within max_trials=" + std::to_string(distribution->max_trials) +
                                     " draws; the last one " + describe(last, occupancy, robot).problem,
                                 "a pose inside the arena, clear of boxes and of robots already placed: widen the "
                                 "distribution, lower quantity or raise max_trials");
        }
        occupancy.add(robot);
        generated[e].push_back(std::move(robot));
      }
    }

    for (std::size_t e = 0; e < entries_.size(); ++e) {
      if (const auto* fixed = std::get_if<FixedRobot>(&entries_[e])) {
        scenario_.robots.push_back(fixed->site.def);
      } else {
        for (RobotDef& robot : generated[e]) scenario_.robots.push_back(std::move(robot));
      }
    }
  }

  struct IdClaim {
    std::string id;
    const XMLElement* element;
    const char* what;
  };

  const Reader& reader_;
  const LoadOptions& options_;
  Scenario scenario_;
  const XMLElement* faults_ = nullptr;   // read after the robots are placed
  const XMLElement* network_ = nullptr;  // likewise
  std::vector<ArenaEntry> entries_;  // robots and distributes, in file order
  std::vector<IdClaim> id_claims_;   // every entity id, in file order
};

// XML 1.0's Char production: #x9 | #xA | #xD | [#x20-#xD7FF] | [#xE000-#xFFFD] | [#x10000-#x10FFFF].
bool is_xml_char(std::uint64_t code) {
  return code == 0x9 || code == 0xA || code == 0xD || (code >= 0x20 && code <= 0xD7FF) ||
         (code >= 0xE000 && code <= 0xFFFD) || (code >= 0x10000 && code <= 0x10FFFF);
}

// A pass over the raw text before tinyxml2 reads it, for what tinyxml2 lets through or handles badly:
//  - character references to code points XML does not allow: tinyxml2 expands them unchecked, so "&#0;" ends a
//    value there (length="10&#0;000" would silently read as 10) and "&#x110000;" becomes bytes that are not UTF-8;
//  - elements with very many attributes: tinyxml2 compares each attribute with all the earlier ones of its
//    element, so 100k attributes on one element take half a minute, and a 16 MB file of them hours.
// Comments and CDATA sections are skipped: "&#" and "=" are only text there.
class RawTextCheck {
 public:
  RawTextCheck(const std::string& text, const Reader& reader) : text_(text), reader_(reader) {}

  void run() {
    while (at_ < text_.size()) {
      if (starts("<!--")) {
        skip_past("-->");
      } else if (starts("<![CDATA[")) {
        skip_past("]]>");
      } else if (text_[at_] == '<' && at_ + 1 < text_.size() && std::strchr("!?/", text_[at_ + 1]) == nullptr) {
        start_tag();
      } else if (text_[at_] == '&') {
        reference();
      } else {
        advance();
      }
    }
  }

 private:
  bool starts(const char* prefix) const { return text_.compare(at_, std::strlen(prefix), prefix) == 0; }

  void advance() {
    if (text_[at_] == '\n') ++line_;
    ++at_;
  }

  void skip_past(const char* end) {
    const std::size_t found = text_.find(end, at_);
    const std::size_t stop = found == std::string::npos ? text_.size() : found + std::strlen(end);
    while (at_ < stop) advance();
  }

  // From '<' to the '>' that ends the tag (or to a '<' that makes it malformed, which tinyxml2 reports).
  void start_tag() {
    const std::size_t tag_line = line_;
    std::size_t attributes = 0;
    char quote = 0;
    advance();
    while (at_ < text_.size()) {
      const char c = text_[at_];
      if (quote != 0) {
        if (c == '&') {
          reference();
          continue;
        }
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '=') {
        if (++attributes > kMaxAttributes) {
          reader_.fail("line " + std::to_string(tag_line),
                       "more than " + std::to_string(kMaxAttributes) + " attributes on one element",
                       "at most " + std::to_string(kMaxAttributes) + " per element");
        }
      } else if (c == '>' || c == '<') {
        return;
      }
      advance();
    }
  }

  // At '&': a character reference "&#N;" or "&#xH;" must name an XML character; anything else is left to tinyxml2.
  void reference() {
    if (!starts("&#")) {
      advance();
      return;
    }
    const std::size_t begin = at_;
    const bool hex = at_ + 2 < text_.size() && text_[at_ + 2] == 'x';
    std::size_t end = at_ + (hex ? 3 : 2);
    std::uint64_t code = 0;
    while (end < text_.size()) {
      const auto c = static_cast<unsigned char>(text_[end]);
      const int digit = std::isdigit(c) ? c - '0' : (hex && std::isxdigit(c)) ? (c | 0x20) - 'a' + 10 : -1;
      if (digit < 0) break;
      code = std::min<std::uint64_t>(code * (hex ? 16 : 10) + static_cast<unsigned>(digit), 0x110000);  // saturates
      ++end;
    }
    if (end < text_.size() && text_[end] == ';' && !is_xml_char(code)) {
      reader_.fail("line " + std::to_string(line_),
                   "character reference " + quoted(text_.substr(begin, end + 1 - begin)) + " is not an XML character",
                   "#x9, #xA, #xD, #x20-#xD7FF, #xE000-#xFFFD or #x10000-#x10FFFF");
    }
    at_ = end;
  }

  const std::string& text_;
  const Reader& reader_;
  std::size_t at_ = 0;
  std::size_t line_ = 1;
};

}  // namespace

Scenario parse_scenario(const std::string& xml_text, const std::string& name, const LoadOptions& options) {
  const Reader reader(name);
  if (xml_text.size() > kMaxFileBytes) {
    reader.fail("/", "file too large: " + std::to_string(xml_text.size()) + " bytes",
                "at most " + std::to_string(kMaxFileBytes) + " bytes");
  }
  if (const std::size_t nul = xml_text.find('\0'); nul != std::string::npos) {
    reader.fail("byte " + std::to_string(nul), "NUL character in the file", "a text XML file");
  }
  RawTextCheck(xml_text, reader).run();
  tinyxml2::XMLDocument document;
  document.Parse(xml_text.data(), xml_text.size());
  if (document.Error()) {
    // ErrorStr() is "Error=NAME ErrorID=.. (0x..) Line number=..: detail"; keep the name and the detail.
    std::string problem = std::string("malformed XML: ") + document.ErrorName();
    const std::string detail_text = document.ErrorStr();
    if (const std::size_t at = detail_text.find("Line number="); at != std::string::npos) {
      if (const std::size_t colon = detail_text.find(": ", at); colon != std::string::npos) {
        problem += ": " + detail::one_line(detail_text.substr(colon + 2), 120);
      }
    }
    reader.fail("line " + std::to_string(document.ErrorLineNum()), problem, "well-formed XML");
  }
  const XMLElement* root = document.RootElement();
  if (root == nullptr) reader.fail("/", "no root element", "<argos-configuration>");
  if (std::string(root->Name()) != "argos-configuration") {
    reader.fail(*root, "wrong root element " + quoted(root->Name()), "<argos-configuration>");
  }
  if (const XMLElement* second = root->NextSiblingElement()) {
    reader.fail(*second, "a second root element", "exactly one <argos-configuration>");
  }
  return Loader(reader, options).load(*root);
}

Scenario load_scenario(const std::string& path, const LoadOptions& options) {
  const Reader reader(path);
  auto cannot_open = [&](int error) { reader.fail("/", "cannot open", std::generic_category().message(error)); };
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) cannot_open(errno);
  struct stat info {};
  if (::fstat(::fileno(file.get()), &info) != 0) cannot_open(errno);
  if (!S_ISREG(info.st_mode)) reader.fail("/", "cannot open", "not a regular file");
  if (static_cast<std::uint64_t>(info.st_size) > kMaxFileBytes) {
    reader.fail("/", "file too large: " + std::to_string(info.st_size) + " bytes",
                "at most " + std::to_string(kMaxFileBytes) + " bytes");
  }
  // Stop one chunk past the limit whatever the file does meanwhile; parse_scenario reports the size.
  std::string text;
  char chunk[1 << 16];
  while (text.size() <= kMaxFileBytes) {
    const std::size_t got = std::fread(chunk, 1, sizeof chunk, file.get());
    if (got == 0) break;
    text.append(chunk, got);
  }
  if (std::ferror(file.get())) cannot_open(errno);
  return parse_scenario(text, path, options);
}

}  // namespace swarm::scenario
