#include "world/server/world_server.hpp"

#include <spdlog/spdlog.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/topics.hpp"
#include "world/server/pose_log.hpp"
#include "world/world.hpp"

namespace swarm::world {
namespace {

namespace msg = swarm_msgs::msg;
using Clock = std::chrono::steady_clock;
using scenario::RobotKind;
using scenario::TimeMode;

constexpr std::uint32_t kNoTick = std::numeric_limits<std::uint32_t>::max();

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool finite(double v) { return std::isfinite(v); }

// What the world knows of one agent's commands. Guarded by Barrier::mutex.
struct CommandSlot {
  bool has_pending = false;        // a command newer than the last applied one is waiting
  FootBotCommandIn foot_bot;
  EyeBotCommandIn eye_bot;
  std::uint32_t pending_tick = kNoTick;
  std::uint32_t last_tick = kNoTick;  // newest tick answered
  bool responsive = true;          // the lockstep barrier waits for this agent
  bool heard = false;              // at least one valid command ever
  Clock::time_point last_heard{};
  int alive_writers = 0;           // DDS liveliness of the agent's command writer
  std::uint64_t received = 0, missed = 0, rejected = 0, late = 0;
};

// The lockstep barrier and the command mailbox, shared by the DDS listener threads and the step loop.
struct Barrier {
  std::mutex mutex;
  std::condition_variable arrived;
  std::uint32_t tick = 0;          // the tick whose readings are out
  int answered = 0;                // responsive agents that answered `tick`
  std::vector<CommandSlot> slots;
  std::vector<bool> answered_tick;
};

using FootBotSensorsWriter = wire::Writer<msg::FootBotSensors, msg::FootBotSensorsPubSubType>;
using EyeBotSensorsWriter = wire::Writer<msg::EyeBotSensors, msg::EyeBotSensorsPubSubType>;
using FootBotCommandReader = wire::Reader<msg::FootBotCommand, msg::FootBotCommandPubSubType>;
using EyeBotCommandReader = wire::Reader<msg::EyeBotCommand, msg::EyeBotCommandPubSubType>;
using StatusWriter = wire::Writer<msg::WorldStatus, msg::WorldStatusPubSubType>;

AirframeMode to_airframe_mode(msg::FlightMode mode) {
  switch (mode) {
    case msg::GO_TO: return AirframeMode::GoTo;
    case msg::VELOCITY: return AirframeMode::Velocity;
    case msg::LAND: return AirframeMode::Land;
    case msg::HOLD:
    default: return AirframeMode::Hold;
  }
}

msg::FlightState to_wire(AirframeFlightState state) {
  switch (state) {
    case AirframeFlightState::TakingOff: return msg::TAKING_OFF;
    case AirframeFlightState::Flying: return msg::FLYING;
    case AirframeFlightState::Landing: return msg::LANDING;
    case AirframeFlightState::Landed:
    default: return msg::LANDED;
  }
}

void fill_rab(const std::vector<RabPacketOut>& inbox, std::vector<msg::RabPacket>& out) {
  out.resize(inbox.size());
  for (std::size_t p = 0; p < inbox.size(); ++p) {
    out[p].range(static_cast<float>(inbox[p].range));
    out[p].horizontal_bearing(static_cast<float>(inbox[p].horizontal_bearing));
    out[p].vertical_bearing(static_cast<float>(inbox[p].vertical_bearing));
    out[p].data(inbox[p].payload);
  }
}

class Server {
 public:
  Server(const scenario::Scenario& scenario, const ServerOptions& options)
      : scenario_(scenario), options_(options), world_(scenario), participant_(wire::ParticipantOptions{options.domain, "swarm_world"}) {
    const std::size_t n = world_.robot_count();
    barrier_.slots.resize(n);
    barrier_.answered_tick.assign(n, false);
    foot_bot_writers_.resize(n);
    eye_bot_writers_.resize(n);
    foot_bot_readers_.resize(n);
    eye_bot_readers_.resize(n);
    foot_bot_msgs_.resize(n);
    eye_bot_msgs_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::string& id = world_.robot(i).id;
      auto on_liveliness = [this, i](int alive) {
        std::lock_guard<std::mutex> lock(barrier_.mutex);
        barrier_.slots[i].alive_writers = alive;
      };
      if (world_.robot(i).kind == RobotKind::FootBot) {
        foot_bot_writers_[i] = std::make_unique<FootBotSensorsWriter>(participant_, wire::sensors_topic(id),
                                                                      wire::sensors_writer_qos());
        foot_bot_readers_[i] = std::make_unique<FootBotCommandReader>(
            participant_, wire::command_topic(id), wire::command_reader_qos(),
            [this, i](const msg::FootBotCommand& command) { on_foot_bot_command(i, command); }, on_liveliness);
      } else {
        eye_bot_writers_[i] = std::make_unique<EyeBotSensorsWriter>(participant_, wire::sensors_topic(id),
                                                                    wire::sensors_writer_qos());
        eye_bot_readers_[i] = std::make_unique<EyeBotCommandReader>(
            participant_, wire::command_topic(id), wire::command_reader_qos(),
            [this, i](const msg::EyeBotCommand& command) { on_eye_bot_command(i, command); }, on_liveliness);
      }
    }
    status_writer_ = std::make_unique<StatusWriter>(participant_, wire::world_status_topic(),
                                                    wire::status_writer_qos());
  }

  ServerExit run(const std::atomic<bool>& stop) {
    std::filesystem::create_directories(options_.out_dir);
    if (!wait_for_agents(stop)) return stop ? ServerExit::Interrupted : ServerExit::AgentsMissing;

    const auto total_ticks = static_cast<std::uint64_t>(std::llround(options_.duration *
                                                                     scenario_.experiment.ticks_per_second));
    PoseLog poses(options_.out_dir + "/poses.csv");
    poses.append(world_);
    start_ = Clock::now();
    last_status_ = start_;
    spdlog::info("all {} agents connected; running {} ticks in {} mode", world_.robot_count(),
                 total_ticks == 0 ? std::string("unbounded") : std::to_string(total_ticks),
                 scenario::to_string(options_.mode));

    bool completed = false;
    while (!stop) {
      if (total_ticks != 0 && world_.tick() >= total_ticks) {
        completed = true;
        break;
      }
      const auto publish_start = Clock::now();
      publish_readings();
      const double publish_ms = seconds_between(publish_start, Clock::now()) * 1e3;

      const auto wait_start = Clock::now();
      if (options_.mode == TimeMode::Lockstep) {
        wait_lockstep(stop);
      } else {
        wait_realtime(stop);
      }
      wait_ms_total_ += seconds_between(wait_start, Clock::now()) * 1e3;
      apply_commands();
      update_liveness();

      world_.step();
      world_.profile().publish = publish_ms;
      accumulate_profile();
      if (world_.tick() % static_cast<std::uint32_t>(scenario_.cosim.log_every) == 0) poses.append(world_);
      maybe_publish_status(false);
    }
    poses.flush();
    wall_seconds_ = seconds_between(start_, Clock::now());
    maybe_publish_status(true);
    write_result(completed);
    spdlog::info("{} at tick {} (simulated {:.1f} s in {:.2f} s wall, x{:.1f})",
                 completed ? "completed" : "stopped", world_.tick(), world_.time(), wall_seconds_,
                 wall_seconds_ > 0 ? world_.time() / wall_seconds_ : 0.0);
    return completed ? ServerExit::Completed : ServerExit::Interrupted;
  }

 private:
  // ---- start-up: every agent matched both ways before tick 0 --------------------------------------------
  bool wait_for_agents(const std::atomic<bool>& stop) {
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options_.startup_timeout));
    auto next_report = Clock::now() + std::chrono::seconds(5);
    while (!stop) {
      const std::vector<std::string> missing = unmatched_agents();
      if (missing.empty()) return true;
      const auto now = Clock::now();
      if (now > deadline) {
        spdlog::error("agents not connected after {:.0f} s: {}", options_.startup_timeout, join(missing));
        return false;
      }
      if (now > next_report) {
        spdlog::info("waiting for {} agents: {}", missing.size(), join(missing));
        next_report = now + std::chrono::seconds(5);
      }
      // Start-up only; the step loop never polls. Matching is reported by listeners without a wakeup hook.
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  std::vector<std::string> unmatched_agents() const {
    std::vector<std::string> missing;
    for (std::size_t i = 0; i < world_.robot_count(); ++i) {
      const bool foot_bot = world_.robot(i).kind == RobotKind::FootBot;
      const int writer = foot_bot ? foot_bot_writers_[i]->matched() : eye_bot_writers_[i]->matched();
      const int reader = foot_bot ? foot_bot_readers_[i]->matched() : eye_bot_readers_[i]->matched();
      if (writer == 0 || reader == 0) missing.push_back(world_.robot(i).id);
    }
    return missing;
  }

  static std::string join(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
    return out;
  }

  // ---- publish ---------------------------------------------------------------------------------------------
  void publish_readings() {
    {
      std::lock_guard<std::mutex> lock(barrier_.mutex);
      barrier_.tick = world_.tick();
      barrier_.answered = 0;
      std::fill(barrier_.answered_tick.begin(), barrier_.answered_tick.end(), false);
      // A command for this tick may have raced ahead of the reset (impossible in lockstep: agents answer
      // only the readings they got), so nothing else to carry over.
    }
    for (std::size_t i = 0; i < world_.robot_count(); ++i) {
      if (world_.robot(i).kind == RobotKind::FootBot) {
        const FootBotSenses& senses = world_.foot_bot_senses(i);
        msg::FootBotSensors& out = foot_bot_msgs_[i];
        out.tick(world_.tick());
        out.time(world_.time());
        out.x(senses.pose.x);
        out.y(senses.pose.y);
        out.yaw(senses.pose.yaw);
        for (std::size_t s = 0; s < out.proximity().size(); ++s) {
          out.proximity()[s] = static_cast<float>(senses.proximity.value[s]);
          out.proximity_angle()[s] = static_cast<float>(senses.proximity.angle[s]);
        }
        for (std::size_t g = 0; g < out.ground().size(); ++g) out.ground()[g] = static_cast<float>(senses.ground[g]);
        fill_rab(world_.rab_inbox(i), out.rab());
        foot_bot_writers_[i]->write(out);
      } else {
        const EyeBotSenses& senses = world_.eye_bot_senses(i);
        msg::EyeBotSensors& out = eye_bot_msgs_[i];
        out.tick(world_.tick());
        out.time(world_.time());
        out.x(senses.pose.x);
        out.y(senses.pose.y);
        out.z(senses.pose.z);
        out.yaw(senses.pose.yaw);
        out.altitude(senses.altitude);
        out.flight_state(to_wire(senses.flight_state));
        fill_rab(world_.rab_inbox(i), out.rab());
        eye_bot_writers_[i]->write(out);
      }
    }
  }

  // ---- commands in (DDS listener threads) ------------------------------------------------------------------
  // Returns the slot if the command may be accepted, after the checks common to both kinds.
  CommandSlot* admit(std::size_t i, const std::string& robot, std::uint32_t tick, bool values_finite) {
    CommandSlot& slot = barrier_.slots[i];
    if (robot != world_.robot(i).id || !values_finite) {
      ++slot.rejected;
      return nullptr;
    }
    const std::uint32_t current = barrier_.tick;
    if (tick > current || (slot.last_tick != kNoTick && tick <= slot.last_tick)) {
      ++slot.rejected;  // from the future, or stale / duplicate
      return nullptr;
    }
    slot.heard = true;
    slot.last_heard = Clock::now();
    ++slot.received;
    slot.last_tick = tick;
    if (options_.mode == TimeMode::Lockstep && tick != current) {
      ++slot.late;  // answers an older tick: counted, not applied (its tick's step is done)
      slot.responsive = true;
      return nullptr;
    }
    return &slot;
  }

  void mark_answered(std::size_t i, std::uint32_t tick) {
    CommandSlot& slot = barrier_.slots[i];
    slot.has_pending = true;
    slot.pending_tick = tick;
    if (tick == barrier_.tick && !barrier_.answered_tick[i]) {
      barrier_.answered_tick[i] = true;
      ++barrier_.answered;
      slot.responsive = true;
    }
    barrier_.arrived.notify_one();
  }

  void on_foot_bot_command(std::size_t i, const msg::FootBotCommand& command) {
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    const bool ok = finite(command.left_wheel_speed()) && finite(command.right_wheel_speed());
    CommandSlot* slot = admit(i, command.robot().to_string(), command.tick(), ok);
    if (slot == nullptr) return;
    slot->foot_bot.wheels = WheelSpeeds{command.left_wheel_speed(), command.right_wheel_speed()};
    slot->foot_bot.rab_data = command.rab_data();
    slot->foot_bot.leds = command.led_rgb();
    mark_answered(i, command.tick());
  }

  void on_eye_bot_command(std::size_t i, const msg::EyeBotCommand& command) {
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    const bool ok = finite(command.x()) && finite(command.y()) && finite(command.z()) && finite(command.vx()) &&
                    finite(command.vy()) && finite(command.yaw()) &&
                    static_cast<std::uint32_t>(command.mode()) <= static_cast<std::uint32_t>(msg::LAND);
    CommandSlot* slot = admit(i, command.robot().to_string(), command.tick(), ok);
    if (slot == nullptr) return;
    AirframeSetpoint& setpoint = slot->eye_bot.setpoint;
    setpoint.mode = to_airframe_mode(command.mode());
    setpoint.position = Eigen::Vector3d(command.x(), command.y(), command.z());
    setpoint.velocity = Eigen::Vector2d(command.vx(), command.vy());
    setpoint.yaw = command.yaw();
    slot->eye_bot.rab_data = command.rab_data();
    slot->eye_bot.leds = command.led_rgb();
    mark_answered(i, command.tick());
  }

  // ---- the barrier -----------------------------------------------------------------------------------------
  int responsive_count() const {
    int n = 0;
    for (const auto& slot : barrier_.slots) n += slot.responsive ? 1 : 0;
    return n;
  }

  void wait_lockstep(const std::atomic<bool>& stop) {
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(scenario_.cosim.tick_deadline));
    std::unique_lock<std::mutex> lock(barrier_.mutex);
    while (!stop && barrier_.answered < responsive_count()) {
      // The stop flag is set from a signal handler, which cannot notify; wake up now and then to see it.
      const Clock::time_point wake = std::min<Clock::time_point>(
          deadline, Clock::now() + std::chrono::milliseconds(100));
      barrier_.arrived.wait_until(lock, wake);
      if (Clock::now() >= deadline) break;
    }
    // Whoever was waited for and did not answer missed this tick, and is not waited for again until it answers.
    for (std::size_t i = 0; i < barrier_.slots.size(); ++i) {
      CommandSlot& slot = barrier_.slots[i];
      if (!barrier_.answered_tick[i]) {
        if (slot.responsive && world_.alive(i)) {
          ++slot.missed;
          ++missed_total_;
          spdlog::debug("{} missed the deadline of tick {}", world_.robot(i).id, barrier_.tick);
        }
        slot.responsive = false;
      }
    }
  }

  void wait_realtime(const std::atomic<bool>& stop) {
    const Clock::time_point due = start_ + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>((world_.tick() + 1) * world_.tick_period()));
    while (!stop && Clock::now() < due) {
      std::this_thread::sleep_until(std::min<Clock::time_point>(due, Clock::now() + std::chrono::milliseconds(100)));
    }
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    for (std::size_t i = 0; i < barrier_.slots.size(); ++i) {
      if (!barrier_.answered_tick[i] && world_.alive(i)) {
        ++barrier_.slots[i].missed;
        ++missed_total_;
      }
    }
  }

  void apply_commands() {
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    for (std::size_t i = 0; i < barrier_.slots.size(); ++i) {
      CommandSlot& slot = barrier_.slots[i];
      if (!slot.has_pending) continue;
      slot.has_pending = false;
      if (world_.robot(i).kind == RobotKind::FootBot) {
        world_.set_command(i, slot.foot_bot);
      } else {
        world_.set_command(i, slot.eye_bot);
      }
    }
  }

  // An agent is alive while its command writer's DDS liveliness holds and it spoke within the timeout.
  void update_liveness() {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    for (std::size_t i = 0; i < barrier_.slots.size(); ++i) {
      const CommandSlot& slot = barrier_.slots[i];
      const bool quiet = !slot.heard || seconds_between(slot.last_heard, now) > scenario_.cosim.liveliness_timeout;
      const bool alive = slot.alive_writers > 0 || !quiet;
      const bool was_alive = world_.alive(i);
      if (alive == was_alive) continue;
      if (!alive && seconds_between(start_, now) < scenario_.cosim.liveliness_timeout) continue;
      world_.set_alive(i, alive);
      events_.push_back({{"tick", world_.tick()}, {"time", world_.time()}, {"robot", world_.robot(i).id},
                         {"event", alive ? "alive" : "dead"}});
      if (alive) {
        spdlog::info("{} is back (tick {})", world_.robot(i).id, world_.tick());
      } else {
        spdlog::warn("{} is dead: no command for {:.1f} s (tick {})", world_.robot(i).id,
                     scenario_.cosim.liveliness_timeout, world_.tick());
      }
    }
  }

  // ---- status and results ----------------------------------------------------------------------------------
  void accumulate_profile() {
    const StepProfile& p = world_.profile();
    profile_sum_.commands += p.commands;
    profile_sum_.physics += p.physics;
    profile_sum_.sensing += p.sensing;
    profile_sum_.media += p.media;
    profile_sum_.publish += p.publish;
    profile_sum_.step += p.step;
    ++profiled_ticks_;
  }

  void maybe_publish_status(bool finished) {
    const auto now = Clock::now();
    if (!finished && seconds_between(last_status_, now) < options_.status_period) return;
    const double wall = seconds_between(start_, now);
    const double period_wall = seconds_between(last_status_, now);
    const double period_sim = (world_.tick() - last_status_tick_) * world_.tick_period();
    last_status_ = now;
    last_status_tick_ = world_.tick();

    msg::WorldStatus status;
    status.tick(world_.tick());
    status.time(world_.time());
    status.wall_time(wall);
    status.real_time_factor(period_wall > 0 ? period_sim / period_wall : 0.0);
    status.robots(static_cast<std::uint32_t>(world_.robot_count()));
    status.missed_commands(static_cast<std::uint32_t>(missed_total_));
    status.finished(finished);
    std::uint32_t alive = 0;
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    status.robot_status().resize(std::min<std::size_t>(world_.robot_count(), 1024));
    for (std::size_t i = 0; i < status.robot_status().size(); ++i) {
      const CommandSlot& slot = barrier_.slots[i];
      msg::RobotStatus& rs = status.robot_status()[i];
      rs.robot(world_.robot(i).id);
      rs.alive(world_.alive(i));
      rs.last_command_tick(slot.last_tick);
      rs.commands_received(static_cast<std::uint32_t>(slot.received));
      rs.commands_missed(static_cast<std::uint32_t>(slot.missed));
      rs.commands_rejected(static_cast<std::uint32_t>(slot.rejected));
    }
    for (std::size_t i = 0; i < world_.robot_count(); ++i) alive += world_.alive(i) ? 1 : 0;
    status.alive(alive);
    status_writer_->write(status);
  }

  void write_result(bool completed) {
    nlohmann::json result;
    result["scenario"] = scenario_.file;
    result["seed"] = scenario_.experiment.random_seed;
    result["mode"] = scenario::to_string(options_.mode);
    result["completed"] = completed;
    result["ticks"] = world_.tick();
    result["time"] = world_.time();
    result["wall_time"] = wall_seconds_;
    result["real_time_factor"] = wall_seconds_ > 0 ? world_.time() / wall_seconds_ : 0.0;
    result["missed_commands"] = missed_total_;
    result["robot_collisions"] = world_.robot_collisions();
    const RabStats& rab = world_.rab_stats();
    result["range_and_bearing"] = {{"in_range", rab.in_range}, {"occluded", rab.occluded},
                                   {"dropped", rab.dropped}, {"delivered", rab.delivered}};
    const double n = profiled_ticks_ > 0 ? static_cast<double>(profiled_ticks_) : 1.0;
    result["profile_ms_per_tick"] = {{"commands", profile_sum_.commands / n},
                                     {"physics", profile_sum_.physics / n},
                                     {"sensing", profile_sum_.sensing / n},
                                     {"media", profile_sum_.media / n},
                                     {"publish", profile_sum_.publish / n},
                                     {"waiting_for_agents", wait_ms_total_ / n}};
    nlohmann::json robots = nlohmann::json::array();
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    for (std::size_t i = 0; i < world_.robot_count(); ++i) {
      const CommandSlot& slot = barrier_.slots[i];
      const RobotPose p = world_.pose(i);
      robots.push_back({{"id", world_.robot(i).id},
                        {"kind", scenario::to_string(world_.robot(i).kind)},
                        {"alive", world_.alive(i)},
                        {"final_pose", {{"x", p.x}, {"y", p.y}, {"z", p.z}, {"yaw", p.yaw}}},
                        {"commands_received", slot.received},
                        {"commands_missed", slot.missed},
                        {"commands_late", slot.late},
                        {"commands_rejected", slot.rejected}});
    }
    result["robots"] = robots;
    result["events"] = events_;
    std::ofstream(options_.out_dir + "/world_result.json") << result.dump(2) << "\n";
  }

  const scenario::Scenario& scenario_;
  ServerOptions options_;
  World world_;
  Barrier barrier_;                // outlives the readers whose listeners fill it
  wire::Participant participant_;  // declared before the readers and writers it owns
  std::vector<std::unique_ptr<FootBotSensorsWriter>> foot_bot_writers_;
  std::vector<std::unique_ptr<EyeBotSensorsWriter>> eye_bot_writers_;
  std::vector<std::unique_ptr<FootBotCommandReader>> foot_bot_readers_;
  std::vector<std::unique_ptr<EyeBotCommandReader>> eye_bot_readers_;
  std::unique_ptr<StatusWriter> status_writer_;
  std::vector<msg::FootBotSensors> foot_bot_msgs_;
  std::vector<msg::EyeBotSensors> eye_bot_msgs_;

  Clock::time_point start_{}, last_status_{};
  std::uint32_t last_status_tick_ = 0;
  double wall_seconds_ = 0;
  double wait_ms_total_ = 0;
  std::uint64_t missed_total_ = 0;
  StepProfile profile_sum_;
  std::uint64_t profiled_ticks_ = 0;
  nlohmann::json events_ = nlohmann::json::array();
};

}  // namespace

ServerExit run_world_server(const scenario::Scenario& scenario, const ServerOptions& options,
                            const std::atomic<bool>& stop) {
  try {
    Server server(scenario, options);
    return server.run(stop);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return ServerExit::Error;
  }
}

}  // namespace swarm::world
