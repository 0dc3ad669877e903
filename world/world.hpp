#pragma once
// The simulated world: the immutable scenario (model) plus the mutable state of every robot, stepped as a
// short recipe of named stages, each timed into a per-tick profile (as b2World_Step fills its profile):
//
//   apply commands -> step physics -> sense -> deliver media          (World::step)
//   publish                                                           (world/server, timed into the same profile)
//
// Timing contract (ARGoS CSpace::Update order): the readings of tick k are available after the step that
// reached tick k; commands computed from them are set before the next step() and take effect over
// [k, k+1], so they first show in the readings of tick k+1.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "world/media/rab_medium.hpp"
#include "world/models/eye_bot_airframe.hpp"
#include "world/models/foot_bot_drive.hpp"
#include "world/physics/ground_physics.hpp"
#include "world/sensors/ground.hpp"
#include "world/sensors/obstacles.hpp"
#include "world/sensors/omnidirectional_camera.hpp"
#include "world/sensors/proximity.hpp"

namespace swarm::world {

using LedColors = std::array<std::uint8_t, 36>;  // 12 LEDs x (r, g, b)

struct FootBotCommandIn {
  WheelSpeeds wheels;
  RabBytes rab_data{};
  LedColors leds{};
};

struct EyeBotCommandIn {
  AirframeSetpoint setpoint;
  RabBytes rab_data{};
  LedColors leds{};
};

// Wall-clock milliseconds spent in each stage of the last tick.
struct StepProfile {
  double commands = 0;
  double physics = 0;
  double sensing = 0;
  double media = 0;
  double publish = 0;  // filled by the server
  double step = 0;     // commands + physics + sensing + media
};

struct RobotPose {
  double x = 0, y = 0, z = 0, yaw = 0;
};

struct FootBotSenses {
  RobotPose pose;
  ProximityScan proximity;
  GroundScan ground{};
  std::vector<Blob> camera;  // empty unless the robot's controller lists the omnidirectional camera
};

struct EyeBotSenses {
  RobotPose pose;
  double altitude = 0;
  AirframeFlightState flight_state = AirframeFlightState::Landed;
};

struct WorldParams {
  FootBotDriveParams drive = default_foot_bot_drive();
  GroundPhysicsParams ground;
  EyeBotAirframeParams airframe = default_eye_bot_airframe();
  ProximityParams proximity = default_proximity();
  GroundSensorParams ground_sensor = default_ground_sensor();  // noise_level comes from the scenario, per robot
  LedRingParams led_ring = default_led_ring();
  double camera_elevation = default_omnidirectional_camera().elevation;
  double foot_bot_height = 0.146;   // m, body height (occludes range-and-bearing below it)
  double foot_bot_rab_height = 0.1; // m, height of the foot-bot's range-and-bearing ring
  double eye_bot_height = 0.2;      // m, vertical extent of an eye-bot's body around its centre
  // Threads for the sensing and media stages, [1, 256]: the calling thread plus threads - 1 workers. The
  // results do not depend on it, bit for bit (each robot's readings and inbox are its own, counters are
  // integers). Physics stays on the calling thread: Box2D 2.4 steps one world on one thread.
  int threads = 1;
};

WorldParams default_world_params();

class World {
 public:
  World(const scenario::Scenario& scenario, const WorldParams& params = default_world_params());
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const scenario::Scenario& scenario() const { return scenario_; }
  std::size_t robot_count() const { return robots_.size(); }
  const scenario::RobotDef& robot(std::size_t i) const { return scenario_.robots[i]; }

  // Stage 1 inputs, held until changed: a robot without a new command keeps its last one.
  void set_command(std::size_t robot, const FootBotCommandIn& command);
  void set_command(std::size_t robot, const EyeBotCommandIn& command);
  // A dead robot's agent is gone: its wheels stop, an eye-bot holds its position and lands, its LEDs go off.
  void set_alive(std::size_t robot, bool alive);
  bool alive(std::size_t robot) const { return robots_[robot].alive; }

  // Advances one tick: apply commands -> physics -> sense -> media.
  void step();

  std::uint32_t tick() const { return tick_; }
  double time() const { return tick_ * tick_period_; }
  double tick_period() const { return tick_period_; }

  RobotPose pose(std::size_t robot) const;
  // Readings of the current tick, valid until the next step().
  const FootBotSenses& foot_bot_senses(std::size_t robot) const;
  const EyeBotSenses& eye_bot_senses(std::size_t robot) const;
  const std::vector<RabPacketOut>& rab_inbox(std::size_t robot) const { return rab_inbox_[robot]; }
  const LedColors& leds(std::size_t robot) const { return robots_[robot].leds; }

  const StepProfile& profile() const { return profile_; }
  StepProfile& profile() { return profile_; }
  const RabStats& rab_stats() const { return rab_.stats(); }
  std::uint64_t robot_collisions() const { return robot_collisions_; }

 private:
  class WorkerPool;  // world.cpp

  struct RobotSlot {
    scenario::RobotKind kind;
    int engine_index = -1;   // index in GroundPhysics (foot-bots) or airframes_ (eye-bots)
    bool alive = true;
    RabBytes rab_data{};
    LedColors leds{};
    AirframeSetpoint setpoint;   // eye-bots
    WheelSpeeds wheels;          // foot-bots, commanded
    double ground_noise = 0;     // foot-bots: noise_level of their ground sensors
    bool camera_enabled = false;
    OmnidirectionalCameraParams camera;
  };

  void apply_commands();
  void step_physics();
  void sense();
  void gather_led_emitters();
  void deliver_media();
  // body(begin, end) over [0, count), split between the pool's threads (or all here without a pool).
  void parallel_for(std::size_t count, const std::function<void(std::size_t, std::size_t)>& body);

  scenario::Scenario scenario_;
  WorldParams params_;
  double tick_period_;
  std::uint32_t tick_ = 0;
  std::vector<RobotSlot> robots_;
  GroundPhysics ground_;
  std::vector<AirframeState> airframes_;
  ProximityRing proximity_ring_;
  ObstacleSet obstacles_;
  Floor floor_;
  // One noise stream per robot, so ground noise does not depend on the threads; empty when no robot's ground
  // sensors are noisy (a 2.5 kB engine per robot is not worth carrying for nothing).
  std::vector<std::mt19937_64> ground_rngs_;
  std::mt19937_64 unused_rng_;  // handed to noiseless readings, which draw nothing
  bool any_camera_ = false;
  double camera_reach_ = 0;            // longest camera range, m
  std::vector<LedEmitter> emitters_;   // foot-bots with a lit LED, this tick
  EmitterGrid emitter_grid_;
  RabMedium rab_;
  std::vector<RabDevice> rab_devices_;
  std::vector<std::vector<RabPacketOut>> rab_inbox_;
  std::vector<FootBotSenses> foot_bot_senses_;  // indexed by robot (unused slots for eye-bots)
  std::vector<EyeBotSenses> eye_bot_senses_;
  StepProfile profile_;
  std::uint64_t robot_collisions_ = 0;
  std::unique_ptr<WorkerPool> pool_;  // null for one thread
};

}  // namespace swarm::world
