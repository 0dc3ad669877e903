#pragma once
// A scenario as described by an `experiments/*.argos` file: the immutable model of an experiment, loaded and
// validated once (MuJoCo's mjModel, not its mjData). Every process that needs it loads the same file with the
// same seed and gets the same robots in the same places: `distribute` is resolved here, from the seed.
#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace swarm::scenario {

enum class RobotKind { FootBot, EyeBot };
enum class TimeMode { Lockstep, Realtime };

// "foot-bot" / "eye-bot", the names used in the XML and in poses.csv.
const char* to_string(RobotKind kind);
const char* to_string(TimeMode mode);
std::optional<RobotKind> robot_kind_from_string(const std::string& name);
std::optional<TimeMode> time_mode_from_string(const std::string& name);

// A load or validation failure. what() is one line: "<file>: <element path>: <problem> (<allowed>)".
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// <framework><experiment length=".." ticks_per_second=".." random_seed=".."/>
struct ExperimentDef {
  double length = 0.0;          // s, 0 = unbounded (the run ends on --duration or Ctrl-C)
  int ticks_per_second = 10;    // (0, 1000]
  std::uint64_t random_seed = 0;
};

// An RGB colour as ARGoS writes it: a name (black, white, red, green, blue, yellow, magenta, cyan, orange, brown,
// purple, gray10 ... gray90) or "r,g,b" with integers in [0, 255].
struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Color& o) const { return r == o.r && g == o.g && b == o.b; }
};
// ARGoS's CColor names; nullopt for any other name.
std::optional<Color> color_from_name(const std::string& name);
// Every name color_from_name knows, in the order --list prints them.
const std::vector<std::string>& color_names();

// <sensors><footbot_motor_ground noise_level="0"/></sensors> in a controller: the 4 motor ground sensors.
// ARGoS's noise: uniform in [-noise_level, noise_level] added to each reading, then clamped to [0, 1].
struct GroundSensorDef {
  double noise_level = 0.0;       // [0, 1]
};

// <sensors><colored_blob_omnidirectional_camera range="0.56" check_occlusions="true"/></sensors>: blobs of the
// other foot-bots' lit LEDs within `range` (horizontal, from the robot's centre). Off unless listed: it is the
// most expensive sensor per robot.
struct OmnidirectionalCameraDef {
  bool enabled = false;           // listed in the controller's <sensors>
  // m, (0, 10]. ARGoS derives the range from its camera's aperture: tan(70 deg) (0.2887 - 0.085) for the foot-bot
  // (camera 0.2887 m above the floor, LED ring at 0.085 m) = 0.56 m.
  double range = 0.56;
  bool check_occlusions = true;   // a body or wall between the camera and an LED hides the LED
};

// <controllers><NAME id=".."><params a="1" b="2"/></NAME></controllers>
// NAME is the controller's registered name (swarm_agent --list); params are passed to it verbatim as strings
// and validated by the controller registry.
struct ControllerDef {
  std::string id;
  std::string name;
  std::map<std::string, std::string> params;
  // ARGoS device names from <sensors>/<actuators>, in file order (e.g. "positioning", "range_and_bearing").
  std::vector<std::string> sensors;
  std::vector<std::string> actuators;
  // Parameters of the devices the world simulates differently per robot (read from their <sensors> elements).
  GroundSensorDef ground;
  OmnidirectionalCameraDef camera;
};

// Impairment of one direction of one robot's link between its agent and the world (see
// world/server/impairment.hpp). <cosimulation><network><link robot="*|ID" direction="sensors|commands|both"
// latency="0.05" jitter="0.01" loss="0.2" bandwidth="0" reorder="0"/></network>; entries apply in file order,
// robot="*" to every robot, so a later per-robot entry overrides a global one.
struct LinkImpairmentDef {
  double latency = 0;    // s, [0, 10]
  double jitter = 0;     // s, [0, 10]
  double loss = 0;       // [0, 1]
  double bandwidth = 0;  // bytes/s, 0 = unlimited, [0, 1e9]
  double reorder = 0;    // [0, 1]
  bool active() const { return latency > 0 || jitter > 0 || loss > 0 || bandwidth > 0 || reorder > 0; }
};

// One robot entity, after `distribute` has been resolved.
struct RobotDef {
  std::string id;                 // unique, [A-Za-z0-9_]{1,15} (it is a DDS topic segment and a CSV field)
  RobotKind kind = RobotKind::FootBot;
  Eigen::Vector3d position{0, 0, 0};  // m; z = 0 for foot-bots, z >= 0 for eye-bots (0 = landed)
  double yaw = 0.0;               // rad (the file gives degrees, ARGoS's "yaw,pitch,roll" orientation)
  std::string controller;         // a ControllerDef id
  double rab_range = 3.0;         // m, range of this robot's range-and-bearing emitter, (0, 100]
  LinkImpairmentDef sensors_link;   // world -> agent
  LinkImpairmentDef commands_link;  // agent -> world
};

// A static box (walls are boxes, as in ARGoS). Footprint centred on `position`, `size` = (x, y, z) extents.
struct BoxDef {
  std::string id;
  Eigen::Vector3d position{0, 0, 0};  // centre of the bottom face
  Eigen::Vector3d size{1, 1, 1};
  double yaw = 0.0;
};

// A static cylinder: <cylinder id=".." radius=".." height=".." movable="false"><body position="x,y,z"/></cylinder>
struct CylinderDef {
  std::string id;
  Eigen::Vector3d position{0, 0, 0};  // centre of the bottom face
  double radius = 0.1;                // m, (0, 10000]
  double height = 0.5;                // m, (0, 10000]
};

// One marker painted on the floor; markers are painted in file order, a later one over an earlier one.
//   <circle center="x,y" radius="r" color=".."/>
//   <rectangle center="x,y" size="w,h" orientation="yaw_degrees" color=".."/>
//   <line from="x,y" to="x,y" width="w" color=".."/>         (a rectangle of width w from `from` to `to`)
struct FloorMarkerDef {
  enum class Shape { Circle, Rectangle, Line };
  Shape shape = Shape::Circle;
  Eigen::Vector2d center{0, 0};       // circle, rectangle
  double radius = 0;                  // circle, m
  Eigen::Vector2d size{0, 0};         // rectangle (x, y) extents, m
  double yaw = 0;                     // rectangle, rad
  Eigen::Vector2d from{0, 0}, to{0, 0};  // line
  double width = 0;                   // line, m
  Color color;
};

// <arena><floor id="floor" color="white"> markers </floor></arena>: what the ground sensors read. The floor
// is `color` everywhere no marker covers (ARGoS's floor entity, drawn from this description instead of an image).
struct FloorDef {
  Color color{255, 255, 255};
  std::vector<FloorMarkerDef> markers;
};

struct ArenaDef {
  Eigen::Vector3d size{10, 10, 3};    // m
  Eigen::Vector3d center{0, 0, 0};
  std::vector<BoxDef> boxes;
  std::vector<CylinderDef> cylinders;
  FloorDef floor;
};

// <media><range_and_bearing id=".." check_occlusions="true" noise_std_dev="0" packet_drop_prob="0"/></media>
struct RabMediumDef {
  bool present = false;
  std::string id = "rab";
  bool check_occlusions = true;
  double noise_std_dev = 0.0;     // m of range noise; bearings get noise_std_dev / range rad. [0, 1]
  double packet_drop_prob = 0.0;  // [0, 1]
};

// <physics_engines><dynamics2d id=".." iterations="10"/><pointmass3d id=".."/></physics_engines>
struct PhysicsDef {
  int iterations = 10;            // physics sub-steps per tick, [1, 100]
};

// The co-simulation section, an extension of ARGoS's format:
// <cosimulation><time mode="lockstep" tick_deadline="1.0" liveliness_timeout="1.0"/><output log_every="1"/>
// </cosimulation>
struct CosimDef {
  TimeMode mode = TimeMode::Lockstep;
  double tick_deadline = 1.0;        // s, (0, 60]: how long a lockstep tick waits for a command
  double liveliness_timeout = 1.0;   // s, (0, 60]: silence after which an agent is marked dead
  int log_every = 1;                 // ticks between rows of poses.csv, [1, 100000]
  // Realtime only, [0, 0.9]: the share of the tick period over which the world spreads the robots' readings,
  // robot i of n leaving i/n of the way into it, so that the agents' control loops run out of phase as real
  // robots' do instead of all waking at the tick's start. 0: every reading leaves at the start of the tick.
  double reading_spread = 0.0;
};

// One scheduled fault (<cosimulation><faults>): at simulated `time`, the orchestrator does `action` to the
// agent process of `robot`. `chaos` entries are expanded at load time, from the scenario seed, into faults
// on robots drawn uniformly, so a schedule is reproducible from the seed.
//   <faults>
//     <fault time="10" action="kill" robot="fb1"/>           kill | stop | cont | restart
//     <chaos action="kill" rate="0.05" start="5" end="50" restart_after="10"/>
//   </faults>
enum class FaultAction { Kill, Stop, Continue, Restart };
const char* to_string(FaultAction action);
std::optional<FaultAction> fault_action_from_string(const std::string& name);

struct FaultDef {
  double time = 0;                // simulated s, [0, 1e7]
  FaultAction action = FaultAction::Kill;
  std::string robot;              // an existing robot id
  bool chaos = false;             // generated by a <chaos> element
};

// The tick a fault applies at in lockstep: the first tick whose simulated time (tick / ticks_per_second) is at
// least `time`. A time within a millionth of a tick above a tick boundary counts as that boundary, since decimal
// times are not exact in binary (0.3 s at 10 ticks/s is tick 3, though 0.3 * 10 is 3.0000000000000004).
std::uint64_t fault_tick(double time, int ticks_per_second);

struct Scenario {
  std::string file;               // path as given
  ExperimentDef experiment;
  std::vector<ControllerDef> controllers;
  ArenaDef arena;
  std::vector<RobotDef> robots;   // in file order; `distribute` entities in the order they were generated
  RabMediumDef rab;
  PhysicsDef physics;
  CosimDef cosim;
  std::vector<FaultDef> faults;   // sorted by time (stable: file order for equal times)

  const ControllerDef* find_controller(const std::string& id) const;
  const RobotDef* find_robot(const std::string& id) const;
};

// The loader's work budget for `distribute` (a count, so the limit is the same on every machine): every draw of
// a pose is tested against every box and the arena, and all the <distribute>s of a file together may make at most
// kMaxPlacementWork such tests, i.e. kMaxPlacementWork / (1 + boxes) draws. 10000 robots among 1000 boxes fit in
// it at 10 draws each, the thesis takes a few dozen; it takes about a second. A file that needs more is refused
// ("placement takes too long"), as are files over kMaxFaults scheduled faults (fixed ones and chaos together).
inline constexpr std::uint64_t kMaxPlacementWork = 100'000'000;
inline constexpr std::size_t kMaxFaults = 100'000;

struct LoadOptions {
  std::optional<std::uint64_t> seed;  // overrides framework/experiment/@random_seed
};

// Loads, resolves `distribute`, and validates. Throws ScenarioError.
Scenario load_scenario(const std::string& path, const LoadOptions& options = {});
// Same, from XML text; `name` stands for the file in error messages.
Scenario parse_scenario(const std::string& xml_text, const std::string& name, const LoadOptions& options = {});

}  // namespace swarm::scenario
