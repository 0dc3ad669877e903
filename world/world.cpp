#include "world/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace swarm::world {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// splitmix64: derives independent, reproducible seeds for each random stream from the scenario seed.
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

RabMediumParams rab_params(const scenario::RabMediumDef& def) {
  RabMediumParams params;
  params.check_occlusions = def.check_occlusions;
  params.noise_std_dev = def.noise_std_dev;
  params.packet_drop_prob = def.packet_drop_prob;
  return params;
}

Floor floor_from(const scenario::FloorDef& def) {
  Floor floor;
  floor.brightness = color_brightness(def.color.r, def.color.g, def.color.b);
  for (const scenario::FloorMarkerDef& m : def.markers) {
    FloorMarker marker;
    marker.brightness = color_brightness(m.color.r, m.color.g, m.color.b);
    switch (m.shape) {
      case scenario::FloorMarkerDef::Shape::Circle:
        marker.shape = FloorMarker::Shape::Circle;
        marker.center = m.center;
        marker.radius = m.radius;
        break;
      case scenario::FloorMarkerDef::Shape::Rectangle:
        marker.shape = FloorMarker::Shape::Rectangle;
        marker.center = m.center;
        marker.half_extents = m.size / 2.0;
        marker.yaw = m.yaw;
        break;
      case scenario::FloorMarkerDef::Shape::Line:
        marker.shape = FloorMarker::Shape::Line;
        marker.from = m.from;
        marker.to = m.to;
        marker.width = m.width;
        break;
    }
    floor.markers.push_back(marker);
  }
  return floor;
}

}  // namespace

WorldParams default_world_params() { return WorldParams{}; }

// threads - 1 worker threads that wait for work. parallel_for splits [0, count) into `threads` contiguous
// parts, runs the first on the calling thread and the others on the workers, and returns when all are done.
// The split never changes the results: the stages hand it per-robot work only.
class World::WorkerPool {
 public:
  explicit WorkerPool(int threads) {
    for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { work(w); });
  }

  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    start_.notify_all();
    for (std::thread& worker : workers_) worker.join();
  }

  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void parallel_for(std::size_t count, const std::function<void(std::size_t, std::size_t)>& body) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      body_ = &body;
      count_ = count;
      pending_ = workers_.size();
      ++round_;
    }
    start_.notify_all();
    run_part(0, body, count);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    body_ = nullptr;
  }

 private:
  std::size_t parts() const { return workers_.size() + 1; }

  void run_part(std::size_t part, const std::function<void(std::size_t, std::size_t)>& body, std::size_t count) {
    const std::size_t begin = count * part / parts();
    const std::size_t end = count * (part + 1) / parts();
    if (begin < end) body(begin, end);
  }

  void work(int part) {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      start_.wait(lock, [&] { return stop_ || round_ != seen; });
      if (stop_) return;
      seen = round_;
      const auto* body = body_;
      const std::size_t count = count_;
      lock.unlock();
      run_part(static_cast<std::size_t>(part), *body, count);
      lock.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(std::size_t, std::size_t)>* body_ = nullptr;
  std::size_t count_ = 0;
  std::size_t pending_ = 0;
  std::uint64_t round_ = 0;
  bool stop_ = false;
};

World::World(const scenario::Scenario& scenario, const WorldParams& params)
    : scenario_(scenario),
      params_(params),
      tick_period_(1.0 / scenario.experiment.ticks_per_second),
      ground_(params.ground, params.drive, scenario.arena.boxes, scenario.arena.cylinders),
      proximity_ring_(make_proximity_ring(params.proximity)),
      obstacles_(std::max(1.0, params.proximity.range + params.proximity.body_radius)),
      floor_(floor_from(scenario.arena.floor)),
      rab_(rab_params(scenario.rab), mix_seed(scenario.experiment.random_seed, 1)) {
  if (params.threads < 1 || params.threads > 256) {
    throw std::invalid_argument("WorldParams::threads = " + std::to_string(params.threads) +
                                ": allowed 1 to 256");
  }
  if (params.threads > 1) pool_ = std::make_unique<WorkerPool>(params.threads);
  robots_.reserve(scenario_.robots.size());
  for (const auto& def : scenario_.robots) {
    RobotSlot slot;
    slot.kind = def.kind;
    if (def.kind == scenario::RobotKind::FootBot) {
      slot.engine_index = ground_.add_foot_bot(def.position.x(), def.position.y(), def.yaw);
      if (const scenario::ControllerDef* controller = scenario_.find_controller(def.controller)) {
        slot.ground_noise = controller->ground.noise_level;
        slot.camera_enabled = controller->camera.enabled;
        slot.camera.range = controller->camera.range;
        slot.camera.check_occlusions = controller->camera.check_occlusions;
        slot.camera.elevation = params_.camera_elevation;
      }
      if (slot.camera_enabled) {
        any_camera_ = true;
        camera_reach_ = std::max(camera_reach_, slot.camera.range + params_.led_ring.radius);
      }
    } else {
      AirframeState air;
      air.position = def.position;
      air.yaw = def.yaw;
      air.flight_state = def.position.z() > params_.airframe.takeoff_altitude ? AirframeFlightState::Flying
                                                                               : AirframeFlightState::Landed;
      slot.setpoint.mode = AirframeMode::Hold;
      slot.setpoint.position = def.position;
      slot.setpoint.yaw = def.yaw;
      slot.engine_index = static_cast<int>(airframes_.size());
      airframes_.push_back(air);
    }
    robots_.push_back(slot);
  }
  if (std::any_of(robots_.begin(), robots_.end(), [](const RobotSlot& r) { return r.ground_noise > 0; })) {
    // Streams 2 + i: after the medium's stream 1, one per robot.
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      ground_rngs_.emplace_back(mix_seed(scenario_.experiment.random_seed, 2 + i));
    }
  }
  foot_bot_senses_.resize(robots_.size());
  eye_bot_senses_.resize(robots_.size());
  rab_devices_.resize(robots_.size());
  rab_inbox_.resize(robots_.size());
  // Tick 0's readings: the world as the scenario placed it, with nothing emitted yet.
  sense();
  deliver_media();
}

World::~World() = default;

void World::set_command(std::size_t robot, const FootBotCommandIn& command) {
  RobotSlot& slot = robots_.at(robot);
  if (slot.kind != scenario::RobotKind::FootBot) throw std::logic_error("foot-bot command for an eye-bot");
  if (!slot.alive) return;
  slot.wheels = command.wheels;
  slot.rab_data = command.rab_data;
  slot.leds = command.leds;
}

void World::set_command(std::size_t robot, const EyeBotCommandIn& command) {
  RobotSlot& slot = robots_.at(robot);
  if (slot.kind != scenario::RobotKind::EyeBot) throw std::logic_error("eye-bot command for a foot-bot");
  if (!slot.alive) return;
  slot.setpoint = command.setpoint;
  slot.rab_data = command.rab_data;
  slot.leds = command.leds;
}

void World::set_alive(std::size_t robot, bool alive) {
  RobotSlot& slot = robots_.at(robot);
  if (slot.alive == alive) return;
  slot.alive = alive;
  if (!alive) {
    // Safe stop: a foot-bot's motors stop; an eye-bot lands where it is.
    slot.wheels = WheelSpeeds{};
    slot.setpoint.mode = AirframeMode::Land;
    slot.leds = LedColors{};
  }
}

void World::step() {
  auto start = Clock::now();
  apply_commands();
  profile_.commands = ms_since(start);

  auto stage = Clock::now();
  step_physics();
  profile_.physics = ms_since(stage);
  ++tick_;

  stage = Clock::now();
  sense();
  profile_.sensing = ms_since(stage);

  stage = Clock::now();
  deliver_media();
  profile_.media = ms_since(stage);
  profile_.step = ms_since(start);
}

void World::apply_commands() {
  for (const RobotSlot& slot : robots_) {
    if (slot.kind == scenario::RobotKind::FootBot) ground_.set_wheel_command(slot.engine_index, slot.wheels);
  }
}

void World::step_physics() {
  const int substeps = scenario_.physics.iterations;
  ground_.step(tick_period_, substeps);
  robot_collisions_ += static_cast<std::uint64_t>(ground_.new_robot_contacts());
  const double h = tick_period_ / substeps;
  for (const RobotSlot& slot : robots_) {
    if (slot.kind != scenario::RobotKind::EyeBot) continue;
    AirframeState& air = airframes_[slot.engine_index];
    for (int s = 0; s < substeps; ++s) step_airframe(params_.airframe, slot.setpoint, h, air);
  }
  if (!airframes_.empty()) separate_airframes(params_.airframe, airframes_.data(), airframes_.size());
}

RobotPose World::pose(std::size_t robot) const {
  const RobotSlot& slot = robots_.at(robot);
  RobotPose pose;
  if (slot.kind == scenario::RobotKind::FootBot) {
    const FootBotBodyState& body = ground_.foot_bot(slot.engine_index);
    pose.x = body.x;
    pose.y = body.y;
    pose.yaw = body.yaw;
  } else {
    const AirframeState& air = airframes_[slot.engine_index];
    pose.x = air.position.x();
    pose.y = air.position.y();
    pose.z = air.position.z();
    pose.yaw = air.yaw;
  }
  return pose;
}

const FootBotSenses& World::foot_bot_senses(std::size_t robot) const {
  if (robots_.at(robot).kind != scenario::RobotKind::FootBot) throw std::logic_error("not a foot-bot");
  return foot_bot_senses_[robot];
}

const EyeBotSenses& World::eye_bot_senses(std::size_t robot) const {
  if (robots_.at(robot).kind != scenario::RobotKind::EyeBot) throw std::logic_error("not an eye-bot");
  return eye_bot_senses_[robot];
}

void World::sense() {
  // What the sensors see this tick: every robot body and box as a vertical prism.
  obstacles_.clear();
  for (const auto& box : scenario_.arena.boxes) {
    BoxShape shape;
    shape.center = box.position.head<2>();
    shape.half_extents = box.size.head<2>() / 2.0;
    shape.yaw = box.yaw;
    shape.z_min = box.position.z();
    shape.z_max = box.position.z() + box.size.z();
    obstacles_.add_box(shape);
  }
  for (const auto& cylinder : scenario_.arena.cylinders) {
    CircleShape shape;
    shape.center = cylinder.position.head<2>();
    shape.radius = cylinder.radius;
    shape.z_min = cylinder.position.z();
    shape.z_max = cylinder.position.z() + cylinder.height;
    obstacles_.add_circle(shape);  // owner -1: never ignored, like a box
  }
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const RobotPose p = pose(i);
    CircleShape circle;
    circle.center = Eigen::Vector2d(p.x, p.y);
    circle.owner = static_cast<std::int32_t>(i);
    if (robots_[i].kind == scenario::RobotKind::FootBot) {
      circle.radius = params_.ground.foot_bot_radius;
      circle.z_min = 0;
      circle.z_max = params_.foot_bot_height;
    } else {
      circle.radius = params_.airframe.radius;
      circle.z_min = p.z - params_.eye_bot_height / 2;
      circle.z_max = p.z + params_.eye_bot_height / 2;
    }
    obstacles_.add_circle(circle);
  }
  obstacles_.build_index();
  if (any_camera_) gather_led_emitters();

  // Each robot's readings are its own (the obstacle set and the emitters are only read, each robot draws from
  // its own noise stream): robots may be sensed in parallel.
  parallel_for(robots_.size(), [this](std::size_t begin, std::size_t end) {
    std::vector<const LedEmitter*> candidates;
    GroundSensorParams ground = params_.ground_sensor;
    for (std::size_t i = begin; i < end; ++i) {
      const RobotPose p = pose(i);
      if (robots_[i].kind == scenario::RobotKind::FootBot) {
        FootBotSenses& senses = foot_bot_senses_[i];
        const RobotSlot& slot = robots_[i];
        const Eigen::Vector2d position(p.x, p.y);
        senses.pose = p;
        senses.proximity = sense_proximity(proximity_ring_, obstacles_, position, p.yaw, static_cast<std::int32_t>(i));
        ground.noise_level = slot.ground_noise;
        senses.ground = sense_ground(ground, floor_, position, p.yaw,
                                     ground_rngs_.empty() ? unused_rng_ : ground_rngs_[i]);
        if (slot.camera_enabled) {
          candidates.clear();
          emitter_grid_.query(position, slot.camera.range + params_.led_ring.radius,
                              [&](std::int32_t e) { candidates.push_back(&emitters_[static_cast<std::size_t>(e)]); });
          sense_omnidirectional_camera(slot.camera, params_.led_ring, position, p.yaw, static_cast<std::int32_t>(i),
                                       candidates, obstacles_, senses.camera);
        }
      } else {
        EyeBotSenses& senses = eye_bot_senses_[i];
        const AirframeState& air = airframes_[robots_[i].engine_index];
        senses.pose = p;
        senses.altitude = air.position.z();
        senses.flight_state = air.flight_state;
      }
    }
  });
}

// The foot-bots a camera can see this tick: those with at least one LED lit.
void World::gather_led_emitters() {
  emitters_.clear();
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const RobotSlot& slot = robots_[i];
    if (slot.kind != scenario::RobotKind::FootBot) continue;
    if (std::all_of(slot.leds.begin(), slot.leds.end(), [](std::uint8_t v) { return v == 0; })) continue;
    const RobotPose p = pose(i);
    LedEmitter emitter;
    emitter.position = Eigen::Vector2d(p.x, p.y);
    emitter.yaw = p.yaw;
    emitter.rgb = slot.leds;
    emitter.owner = static_cast<std::int32_t>(i);
    emitters_.push_back(emitter);
  }
  emitter_grid_.build(emitters_, camera_reach_);
}

void World::parallel_for(std::size_t count, const std::function<void(std::size_t, std::size_t)>& body) {
  if (pool_) {
    pool_->parallel_for(count, body);
  } else if (count > 0) {
    body(0, count);
  }
}

void World::deliver_media() {
  if (!scenario_.rab.present) {
    for (auto& inbox : rab_inbox_) inbox.clear();
    return;
  }
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const RobotPose p = pose(i);
    RabDevice& device = rab_devices_[i];
    const bool foot_bot = robots_[i].kind == scenario::RobotKind::FootBot;
    device.position = Eigen::Vector3d(p.x, p.y, foot_bot ? params_.foot_bot_rab_height : p.z);
    device.yaw = p.yaw;
    device.range = scenario_.robots[i].rab_range;
    device.owner = static_cast<std::int32_t>(i);
    // A robot emits from the tick after its agent first answered; a dead robot's board is off.
    device.emitting = robots_[i].alive && tick_ > 0;
    device.payload = robots_[i].rab_data;
  }
  if (pool_) {
    rab_.deliver(rab_devices_, obstacles_, rab_inbox_,
                 [this](std::size_t count, const std::function<void(std::size_t, std::size_t)>& body) {
                   pool_->parallel_for(count, body);
                 });
  } else {
    rab_.deliver(rab_devices_, obstacles_, rab_inbox_);
  }
}

}  // namespace swarm::world
