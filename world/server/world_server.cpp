#include "world/server/world_server.hpp"

#include <fastdds/rtps/common/InstanceHandle.h>
#include <spdlog/spdlog.h>
#include <swarm_control/swarm_controlPubSubTypes.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <thread>
#include <type_traits>
#include <variant>
#include <vector>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/topics.hpp"
#include "world/server/fault_gate.hpp"
#include "world/server/latency_histogram.hpp"
#include "world/server/led_log.hpp"
#include "world/server/network_link.hpp"
#include "world/server/pose_log.hpp"
#include "world/world.hpp"

namespace swarm::world {
namespace {

namespace msg = swarm_msgs::msg;
namespace dds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using scenario::RobotKind;
using scenario::TimeMode;

constexpr std::uint32_t kNoTick = std::numeric_limits<std::uint32_t>::max();

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Unix time, s: for harnesses that relate the world's moments to their own clock readings.
double epoch_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

bool finite(double v) { return std::isfinite(v); }

// Over UDP (the default transport) every agent's answer to a tick reaches the world's one unicast socket in the
// same millisecond or two; a datagram that finds the socket's buffer full is dropped, and costs a repair in lockstep
// or a missed command in realtime. So the world asks for 4 MB (the kernel caps it at net.core.rmem_max, which is
// 208 KB on a stock Debian: raise it with sysctl for swarms of hundreds; docs/wire.md).
wire::ParticipantOptions world_participant_options(int domain, const std::string& user_data) {
  wire::ParticipantOptions options{domain, "swarm_world", false, user_data};
  options.receive_buffer_bytes = 4u << 20;
  return options;
}

// Why a command was not taken, counted per robot (world_result.json robots[].commands_rejected_by).
enum class Rejection { WrongRobot, NonFinite, BadMode, FutureTick, NotOwner, StaleOrDuplicate };
constexpr const char* kRejectionNames[] = {"wrong_robot", "non_finite", "bad_mode", "future_tick", "not_owner",
                                           "stale_or_duplicate"};
constexpr std::size_t kRejections = std::size(kRejectionNames);

// One agent per robot (docs/wire.md): the command writer whose commands are applied to a robot. The first
// writer of a valid command claims it and keeps it until it leaves, loses its DDS liveliness or is found dead
// (update_liveness); the world names it in every readings sample, so any other agent for the robot learns it lost.
struct Ownership {
  bool claimed = false;
  dds::InstanceHandle_t writer;                 // the owner's command writer
  std::array<std::uint8_t, 12> participant{};   // its GUID prefix
  std::uint32_t pid = 0;                        // as its commands declare it
  std::vector<dds::InstanceHandle_t> refused;   // other writers, each reported once in the log
};

// What the world knows of one agent's commands. Guarded by Barrier::mutex.
struct CommandSlot {
  Ownership owner;
  std::array<std::uint64_t, kRejections> rejected_by{};
  bool has_pending = false;        // a command newer than the last applied one is waiting
  FootBotCommandIn foot_bot;
  EyeBotCommandIn eye_bot;
  std::uint32_t pending_tick = kNoTick;
  std::uint32_t last_tick = kNoTick;  // newest tick answered
  bool responsive = true;          // the lockstep barrier waits for this agent
  bool heard = false;              // at least one valid command ever
  Clock::time_point last_heard{};
  int alive_writers = 0;           // DDS liveliness of the agent's command writer
  bool liveliness_reported = false;  // DDS has told us about the writer's liveliness at least once
  std::optional<Clock::time_point> owing_since;  // published readings it has not answered since then
  std::uint64_t received = 0, missed = 0, rejected = 0, late = 0, repeated = 0;
  Clock::time_point published_at{};  // when this robot's readings of the current tick were written
};

// The lockstep barrier and the command mailbox, shared by the DDS listener threads and the step loop.
struct Barrier {
  std::mutex mutex;
  std::condition_variable arrived;
  std::uint32_t tick = 0;          // the tick whose readings are out
  int answered = 0;                // responsive agents that answered `tick`
  int responsive_floor = 0;        // responsive agents when `tick` went out: none stops being so during a tick
  std::vector<CommandSlot> slots;
  std::vector<bool> answered_tick;
  bool closed = false;             // the run is over: commands and writers coming and going change nothing
  LatencyHistogram round_trip;     // readings written -> the owner's command for that tick taken, s
};

// What the network links (network_link.hpp) carry: readings on their way to an agent, commands on their way in
// with the writer they came from (realtime: the commands are admitted only once the link delivers them).
using SensorsSample = std::variant<msg::FootBotSensors, msg::EyeBotSensors>;
struct CommandSample {
  std::variant<msg::FootBotCommand, msg::EyeBotCommand> command;
  dds::InstanceHandle_t writer;
};

FootBotCommandIn to_command_in(const msg::FootBotCommand& command) {
  FootBotCommandIn in;
  in.wheels = WheelSpeeds{command.left_wheel_speed(), command.right_wheel_speed()};
  in.rab_data = command.rab_data();
  in.leds = command.led_rgb();
  return in;
}

EyeBotCommandIn to_command_in(const msg::EyeBotCommand& command);

using FootBotSensorsWriter = wire::Writer<msg::FootBotSensors, msg::FootBotSensorsPubSubType>;
using EyeBotSensorsWriter = wire::Writer<msg::EyeBotSensors, msg::EyeBotSensorsPubSubType>;

// A command reader that says which writer each sample came from and when a writer stops being alive or leaves:
// wire::Reader hands over samples only, and the world must tell a robot's owner from any other writer.
template <class Msg, class PubSubType>
class CommandReader : private dds::DataReaderListener {
 public:
  using OnSample = std::function<void(const Msg&, const dds::InstanceHandle_t& writer)>;
  using OnLiveliness = std::function<void(int alive_writers)>;
  using OnWriterGone = std::function<void(const dds::InstanceHandle_t& writer, const char* how)>;

  CommandReader(wire::Participant& participant, const std::string& topic_name, OnSample on_sample,
                OnLiveliness on_liveliness, OnWriterGone on_writer_gone)
      : participant_(participant),
        on_sample_(std::move(on_sample)),
        on_liveliness_(std::move(on_liveliness)),
        on_writer_gone_(std::move(on_writer_gone)) {
    reader_ = participant.create_reader(participant.topic<PubSubType>(topic_name), wire::command_reader_qos(), this);
  }
  ~CommandReader() override { participant_.delete_reader(reader_); }
  CommandReader(const CommandReader&) = delete;
  CommandReader& operator=(const CommandReader&) = delete;

  int matched() const { return matched_.load(); }

 private:
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) on_sample_(sample_, info.publication_handle);
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& status) override {
    matched_ = status.current_count;
    if (status.current_count_change < 0) on_writer_gone_(status.last_publication_handle, "left");
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& status) override {
    on_liveliness_(status.alive_count);
    if (status.alive_count_change < 0) on_writer_gone_(status.last_publication_handle, "lost its DDS liveliness");
  }

  wire::Participant& participant_;
  OnSample on_sample_;
  OnLiveliness on_liveliness_;
  OnWriterGone on_writer_gone_;
  Msg sample_;  // reused: one listener thread per reader
  dds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
};
using FootBotCommandReader = CommandReader<msg::FootBotCommand, msg::FootBotCommandPubSubType>;
using EyeBotCommandReader = CommandReader<msg::EyeBotCommand, msg::EyeBotCommandPubSubType>;
using StatusWriter = wire::Writer<msg::WorldStatus, msg::WorldStatusPubSubType>;
using FaultGateWriter = wire::Writer<msg::FaultGate, msg::FaultGatePubSubType>;
using FaultGateDoneReader = wire::Reader<msg::FaultGateDone, msg::FaultGateDonePubSubType>;

AirframeMode to_airframe_mode(std::uint8_t mode) {
  switch (mode) {
    case msg::FLIGHT_MODE_GO_TO: return AirframeMode::GoTo;
    case msg::FLIGHT_MODE_VELOCITY: return AirframeMode::Velocity;
    case msg::FLIGHT_MODE_LAND: return AirframeMode::Land;
    case msg::FLIGHT_MODE_HOLD:
    default: return AirframeMode::Hold;
  }
}

EyeBotCommandIn to_command_in(const msg::EyeBotCommand& command) {
  EyeBotCommandIn in;
  in.setpoint.mode = to_airframe_mode(command.mode());
  in.setpoint.position = Eigen::Vector3d(command.x(), command.y(), command.z());
  in.setpoint.velocity = Eigen::Vector2d(command.vx(), command.vy());
  in.setpoint.yaw = command.yaw();
  in.rab_data = command.rab_data();
  in.leds = command.led_rgb();
  return in;
}

std::uint8_t to_wire(AirframeFlightState state) {
  switch (state) {
    case AirframeFlightState::TakingOff: return msg::FLIGHT_STATE_TAKING_OFF;
    case AirframeFlightState::Flying: return msg::FLIGHT_STATE_FLYING;
    case AirframeFlightState::Landing: return msg::FLIGHT_STATE_LANDING;
    case AirframeFlightState::Landed:
    default: return msg::FLIGHT_STATE_LANDED;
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

void fill_camera(const std::vector<Blob>& blobs, std::vector<msg::Blob>& out) {
  out.resize(blobs.size());
  for (std::size_t b = 0; b < blobs.size(); ++b) {
    out[b].r(blobs[b].r);
    out[b].g(blobs[b].g);
    out[b].b(blobs[b].b);
    out[b].distance(static_cast<float>(blobs[b].distance));
    out[b].angle(static_cast<float>(blobs[b].angle));
  }
}

class Server {
 public:
  Server(const scenario::Scenario& scenario, const ServerOptions& options)
      : scenario_(scenario), options_(options), world_(scenario),
        participant_(world_participant_options(options.domain, options.participant_user_data)) {
    const std::size_t n = world_.robot_count();
    barrier_.slots.resize(n);
    barrier_.answered_tick.assign(n, false);
    owners_seen_.assign(n, false);
    owners_.resize(n);
    foot_bot_writers_.resize(n);
    eye_bot_writers_.resize(n);
    foot_bot_readers_.resize(n);
    eye_bot_readers_.resize(n);
    foot_bot_msgs_.resize(n);
    eye_bot_msgs_.resize(n);
    make_network_links();
    delivered_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::string& id = world_.robot(i).id;
      auto on_liveliness = [this, i](int alive) {
        std::lock_guard<std::mutex> lock(barrier_.mutex);
        barrier_.slots[i].alive_writers = alive;
        barrier_.slots[i].liveliness_reported = true;
      };
      auto on_writer_gone = [this, i](const dds::InstanceHandle_t& writer, const char* how) {
        release_owner(i, writer, how);
      };
      if (world_.robot(i).kind == RobotKind::FootBot) {
        foot_bot_writers_[i] = std::make_unique<FootBotSensorsWriter>(participant_, wire::sensors_topic(id),
                                                                      wire::sensors_writer_qos());
        foot_bot_readers_[i] = std::make_unique<FootBotCommandReader>(
            participant_, wire::command_topic(id),
            [this, i](const msg::FootBotCommand& command, const dds::InstanceHandle_t& writer) {
              on_foot_bot_command(i, command, writer);
            },
            on_liveliness, on_writer_gone);
      } else {
        eye_bot_writers_[i] = std::make_unique<EyeBotSensorsWriter>(participant_, wire::sensors_topic(id),
                                                                    wire::sensors_writer_qos());
        eye_bot_readers_[i] = std::make_unique<EyeBotCommandReader>(
            participant_, wire::command_topic(id),
            [this, i](const msg::EyeBotCommand& command, const dds::InstanceHandle_t& writer) {
              on_eye_bot_command(i, command, writer);
            },
            on_liveliness, on_writer_gone);
      }
    }
    status_writer_ = std::make_unique<StatusWriter>(participant_, wire::world_status_topic(),
                                                    wire::status_writer_qos());
    make_fault_gate();
  }

  ServerExit run(const std::atomic<bool>& stop) {
    std::filesystem::create_directories(options_.out_dir);
    const auto run_start = Clock::now();
    if (!wait_for_agents(stop)) return stop ? ServerExit::Interrupted : ServerExit::AgentsMissing;
    startup_.all_matched = seconds_between(run_start, Clock::now());

    const auto total_ticks = static_cast<std::uint64_t>(std::llround(options_.duration *
                                                                     scenario_.experiment.ticks_per_second));
    PoseLog poses(options_.out_dir + "/poses.csv");
    poses.append(world_);
    LedLog leds(options_.out_dir + "/leds.csv");
    leds.append(world_);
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
      // Scheduled faults of this tick happen before its readings go out (fault_gate.hpp).
      if (!pass_fault_gate(stop)) break;
      const auto publish_start = Clock::now();
      const bool first_tick = world_.tick() == 0;
      publish_readings();
      const double publish_ms = seconds_between(publish_start, Clock::now()) * 1e3;

      const auto wait_start = Clock::now();
      if (options_.mode == TimeMode::Lockstep) {
        wait_lockstep(stop);
      } else {
        wait_realtime(stop);
      }
      wait_ms_total_ += seconds_between(wait_start, Clock::now()) * 1e3;
      // Stopped while waiting: the tick whose readings are out is not stepped, and nobody missed it.
      if (stop || fatal_) break;
      if (first_tick) {
        startup_.first_tick_answered = seconds_between(run_start, Clock::now());
        startup_.first_tick_answered_epoch = epoch_seconds();
      }
      apply_commands();
      update_liveness();

      world_.step();
      world_.profile().publish = publish_ms;
      accumulate_profile();
      if (world_.tick() % static_cast<std::uint32_t>(scenario_.cosim.log_every) == 0) poses.append(world_);
      leds.append(world_);
      maybe_publish_status(false);
      last_tick_wall_ = seconds_between(publish_start, Clock::now());
      tick_wall_.record(last_tick_wall_);
    }
    {
      std::lock_guard<std::mutex> lock(barrier_.mutex);
      barrier_.closed = true;  // agents leave from now on; that is the end of the run, not an event in it
    }
    poses.flush();
    leds.flush();
    wall_seconds_ = seconds_between(start_, Clock::now());
    end_epoch_ = epoch_seconds();
    maybe_publish_status(true);
    write_result(completed);
    if (fatal_) {
      spdlog::error("{} (tick {})", *fatal_, world_.tick());
      return ServerExit::Error;
    }
    spdlog::info("{} at tick {} (simulated {:.1f} s in {:.2f} s wall, x{:.1f})",
                 completed ? "completed" : "stopped", world_.tick(), world_.time(), wall_seconds_,
                 wall_seconds_ > 0 ? world_.time() / wall_seconds_ : 0.0);
    return completed ? ServerExit::Completed : ServerExit::Interrupted;
  }

 private:
  // ---- start-up: every agent matched both ways before tick 0 --------------------------------------------
  // Meanwhile a start-up WorldStatus every status_period (tick 0, not finished; robot_status[].alive: the world's
  // readings writer and command reader have both matched that robot's agent), and one more once all have: what
  // `swarm run` names the robots that never connected from, when its launch deadline passes. A running world's
  // statuses come after a step, so tick >= 1, or finished; the two never read as each other.
  bool wait_for_agents(const std::atomic<bool>& stop) {
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options_.startup_timeout));
    auto next_report = Clock::now() + std::chrono::seconds(5);
    auto next_status = Clock::now();
    while (!stop) {
      const std::vector<bool> matched = matched_agents();
      const std::vector<std::string> missing = unmatched_agents(matched);
      const auto now = Clock::now();
      if (missing.empty() || now >= next_status) {
        publish_startup_status(matched);
        next_status = now + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(options_.status_period));
      }
      if (missing.empty()) return true;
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

  // Per robot: the world's readings writer and command reader have both matched an agent.
  std::vector<bool> matched_agents() const {
    std::vector<bool> matched(world_.robot_count());
    for (std::size_t i = 0; i < world_.robot_count(); ++i) {
      const bool foot_bot = world_.robot(i).kind == RobotKind::FootBot;
      const int writer = foot_bot ? foot_bot_writers_[i]->matched() : eye_bot_writers_[i]->matched();
      const int reader = foot_bot ? foot_bot_readers_[i]->matched() : eye_bot_readers_[i]->matched();
      matched[i] = writer > 0 && reader > 0;
    }
    return matched;
  }

  std::vector<std::string> unmatched_agents(const std::vector<bool>& matched) const {
    std::vector<std::string> missing;
    for (std::size_t i = 0; i < matched.size(); ++i) {
      if (!matched[i]) missing.push_back(world_.robot(i).id);
    }
    return missing;
  }

  static std::string join(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
    return out;
  }

  // ---- the fault gate (lockstep; fault_gate.hpp) ------------------------------------------------------------
  // The world loads the same scenario and seed as the orchestrator, so it knows the expanded schedule. Before a
  // tick with faults due it asks the orchestrator over a reliable, transient-local topic pair
  // (idl/swarm_control.idl) and waits for its answer, so that each fault has happened before the tick's readings
  // go out. From then on the world acts on the schedule in simulated time only (silence, death, revival).
  // Unscheduled faults (`swarm kill`, a kill -9 from outside) keep the wall-clock liveliness of update_liveness.
  void make_fault_gate() {
    if (options_.mode != TimeMode::Lockstep || scenario_.faults.empty()) return;
    if (!options_.fault_gate) {
      spdlog::warn("{} scheduled faults and no --fault-gate: in lockstep only `swarm run` applies them, so this "
                   "run has none", scenario_.faults.size());
      return;
    }
    std::vector<std::string> ids;
    for (std::size_t i = 0; i < world_.robot_count(); ++i) ids.push_back(world_.robot(i).id);
    gate_book_.emplace(scenario_.faults, scenario_.experiment.ticks_per_second, ids,
                       scenario_.cosim.liveliness_timeout);
    gate_writer_ = std::make_unique<FaultGateWriter>(participant_, wire::fault_gate_topic(), wire::control_writer_qos());
    gate_done_reader_ = std::make_unique<FaultGateDoneReader>(
        participant_, wire::fault_gate_done_topic(), wire::control_reader_qos(), [this](const msg::FaultGateDone& d) {
          std::lock_guard<std::mutex> lock(gate_mutex_);
          gate_done_ = d;
          gate_answered_.notify_one();
        });
  }

  // Barrier::mutex held, or the step loop (the only writer of the book).
  bool gate_silent(std::size_t i) const { return gate_book_ && gate_book_->silent(i); }

  std::vector<std::size_t> gate_reviving() const {
    std::vector<std::size_t> out;
    if (!gate_book_) return out;
    for (std::size_t i = 0; i < world_.robot_count(); ++i) {
      if (gate_book_->reviving(i)) out.push_back(i);
    }
    return out;
  }

  static std::string describe(const std::vector<GateFault>& faults) {
    std::string out;
    for (const GateFault& f : faults) {
      out += (out.empty() ? "" : ", ") + std::string(scenario::to_string(f.action)) + " " + f.robot_id;
    }
    return out;
  }

  // False when the run must end here: stopped, or the gate failed (fatal_ says why).
  bool pass_fault_gate(const std::atomic<bool>& stop) {
    if (!gate_book_) return true;
    const std::uint32_t tick = world_.tick();
    const std::vector<GateFault> due = gate_book_->due(tick);
    if (due.empty()) return true;
    msg::FaultGate gate;
    gate.tick(tick);
    gate_writer_->write(gate);
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options_.fault_gate_timeout));
    msg::FaultGateDone done;
    {
      std::unique_lock<std::mutex> lock(gate_mutex_);
      auto confirmed = [&] { return gate_done_ && gate_done_->tick() >= tick; };
      while (!stop && !confirmed() && Clock::now() < deadline) {
        // The stop flag is set from a signal handler, which cannot notify.
        gate_answered_.wait_until(lock, std::min(deadline, Clock::now() + std::chrono::milliseconds(100)));
      }
      if (stop) return false;
      if (!confirmed()) {
        fatal_ = "fault gate of tick " + std::to_string(tick) + ": the orchestrator did not confirm within " +
                 fmt::format("{:g}", options_.fault_gate_timeout) + " s that it applied " + describe(due);
        return false;
      }
      done = *gate_done_;
    }
    if (done.tick() != tick || done.applied() != gate_book_->applied() + due.size()) {
      fatal_ = "fault gate of tick " + std::to_string(tick) + " (" + describe(due) + "): the orchestrator answered tick " +
               std::to_string(done.tick()) + " with " + std::to_string(done.applied()) +
               " faults applied in all, the world's schedule has " +
               std::to_string(gate_book_->applied() + due.size()) + " (not the same scenario and seed?)";
      return false;
    }
    const std::vector<bool> ok(done.ok().begin(), done.ok().end());
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    // The gate belongs to the coming tick: what it does (an owner released) is recorded at it.
    barrier_.tick = tick;
    std::vector<GateEffect> effects;
    try {
      effects = gate_book_->apply(tick, ok);
    } catch (const std::exception& e) {
      fatal_ = e.what();
      return false;
    }
    for (std::size_t f = 0; f < due.size(); ++f) {
      const std::size_t i = due[f].robot;
      CommandSlot& slot = barrier_.slots[i];
      const char* action = scenario::to_string(due[f].action);
      switch (effects[f]) {
        case GateEffect::None:
          spdlog::info("{}: scheduled {} at tick {} changes nothing here{}", due[f].robot_id, action, tick,
                       ok[f] ? "" : " (the orchestrator could not apply it)");
          break;
        case GateEffect::Silenced:
          slot.responsive = false;  // the barrier does not wait for it; its last command holds
          slot.owing_since.reset();
          spdlog::info("{}: agent {} by the fault schedule at tick {}; dead at tick {} unless revived",
                       due[f].robot_id, due[f].action == scenario::FaultAction::Kill ? "killed" : "stopped", tick,
                       tick + gate_book_->dead_after_ticks());
          break;
        case GateEffect::Restarted:
          // The old agent is gone: its successor must be able to claim the robot at once.
          if (slot.owner.claimed) release_owner_locked(i, "was restarted by the fault schedule");
          [[fallthrough]];
        case GateEffect::Revived:
          slot.responsive = true;  // waited for at this tick, with the start-up timeout (wait_lockstep)
          slot.owing_since.reset();
          spdlog::info("{}: agent {} by the fault schedule at tick {}; waiting for its answer", due[f].robot_id,
                       effects[f] == GateEffect::Restarted ? "restarted" : "continued", tick);
          break;
      }
    }
    return true;
  }

  // Barrier::mutex held: a robot whose agent the schedule silenced is alive, and keeps its last command, until
  // the liveliness timeout has passed in simulated time; then dead, as if it had stopped answering.
  void update_scheduled_liveness(std::size_t i) {
    if (!gate_book_->dead_by(i, world_.tick())) return;
    if (barrier_.slots[i].owner.claimed) release_owner_locked(i, "was silenced by the fault schedule");
    if (!world_.alive(i)) return;
    world_.set_alive(i, false);
    record_event(world_.tick(), world_.time(), i, "dead");
    spdlog::warn("{} is dead: silenced by the fault schedule {} ticks ago (tick {})", world_.robot(i).id,
                 gate_book_->dead_after_ticks(), world_.tick());
  }

  // ---- publish ---------------------------------------------------------------------------------------------
  void publish_readings() {
    {
      std::lock_guard<std::mutex> lock(barrier_.mutex);
      barrier_.tick = world_.tick();
      barrier_.answered = 0;
      barrier_.responsive_floor = responsive_count();
      std::fill(barrier_.answered_tick.begin(), barrier_.answered_tick.end(), false);
      for (std::size_t i = 0; i < owners_.size(); ++i) owners_[i] = owner_message(i);
      // A command for this tick may have raced ahead of the reset (impossible in lockstep: agents answer
      // only the readings they got), so nothing else to carry over.
    }
    // Every robot's readings are taken from this tick's state now; they leave now, or spread over the tick.
    for (std::size_t i = 0; i < world_.robot_count(); ++i) fill_readings(i);
    const std::size_t n = world_.robot_count();
    next_reading_ = 0;
    reading_window_ = Clock::duration::zero();
    readings_base_ = Clock::now();
    if (options_.mode == TimeMode::Realtime && scenario_.cosim.reading_spread > 0 && n > 1) {
      // reading_spread of what is left of the tick period after the step, so that a late world shortens the
      // spread instead of sending readings past the tick's end.
      const Clock::duration left = realtime_tick_end() - readings_base_;
      if (left > Clock::duration::zero()) {
        reading_window_ = std::chrono::duration_cast<Clock::duration>(left * scenario_.cosim.reading_spread);
      }
    }
    send_due_readings();
  }

  // Realtime, the end of the current tick: the wall time its commands are due by and the next step starts.
  Clock::time_point realtime_tick_end() const {
    return start_ + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>((world_.tick() + 1) * world_.tick_period()));
  }

  // When robot i's readings leave: i/n of the way through the reading window (all at once without one).
  Clock::time_point reading_due(std::size_t i) const {
    return readings_base_ + reading_window_ * static_cast<Clock::rep>(i) / static_cast<Clock::rep>(world_.robot_count());
  }

  // Sends the readings that are due and returns when the next one is (time_point::max() when all are out).
  Clock::time_point send_due_readings() {
    const std::size_t n = world_.robot_count();
    const Clock::time_point now = Clock::now();
    while (next_reading_ < n && reading_due(next_reading_) <= now) {
      const std::size_t i = next_reading_++;
      reading_offset_.record(seconds_between(readings_base_, Clock::now()));
      if (world_.robot(i).kind == RobotKind::FootBot) {
        send_readings(i, foot_bot_msgs_[i]);
      } else {
        send_readings(i, eye_bot_msgs_[i]);
      }
    }
    return next_reading_ < n ? reading_due(next_reading_) : Clock::time_point::max();
  }

  // What both kinds' readings carry: the tick, its time, the robot's owner and its pose in the plane.
  template <class SensorsMsg, class Pose>
  void fill_common(std::size_t i, const Pose& pose, SensorsMsg& out) const {
    out.tick(world_.tick());
    out.time(world_.time());
    out.owner(owners_[i]);
    out.x(pose.x);
    out.y(pose.y);
    out.yaw(pose.yaw);
  }

  // Robot i's readings of this tick, into its message (sent by send_due_readings).
  void fill_readings(std::size_t i) {
    if (world_.robot(i).kind == RobotKind::FootBot) {
      const FootBotSenses& senses = world_.foot_bot_senses(i);
      msg::FootBotSensors& out = foot_bot_msgs_[i];
      fill_common(i, senses.pose, out);
      for (std::size_t s = 0; s < out.proximity().size(); ++s) {
        out.proximity()[s] = static_cast<float>(senses.proximity.value[s]);
        out.proximity_angle()[s] = static_cast<float>(senses.proximity.angle[s]);
      }
      for (std::size_t g = 0; g < out.ground().size(); ++g) out.ground()[g] = static_cast<float>(senses.ground[g]);
      fill_rab(world_.rab_inbox(i), out.rab());
      fill_camera(senses.camera, out.camera());
    } else {
      const EyeBotSenses& senses = world_.eye_bot_senses(i);
      msg::EyeBotSensors& out = eye_bot_msgs_[i];
      fill_common(i, senses.pose, out);
      out.z(senses.pose.z);
      out.altitude(senses.altitude);
      out.flight_state(to_wire(senses.flight_state));
      fill_rab(world_.rab_inbox(i), out.rab());
    }
  }

  // For the round trip: the time a robot's readings leave, taken just before their DDS write (the robots before
  // it in the publish loop are not its latency, nor is the delay of an impaired link).
  void mark_published(std::size_t i) {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    CommandSlot& slot = barrier_.slots[i];
    slot.published_at = now;
    // It owes an answer from now on (behind an impaired link: from when the link delivers the readings).
    if (!slot.owing_since) slot.owing_since = now;
  }

  // ---- commands in (DDS listener threads) ------------------------------------------------------------------
  // Returns the slot if the command may be accepted, after the checks common to both kinds. `content` is what
  // the kind-specific checks found wrong with the values, if anything.
  CommandSlot* admit(std::size_t i, const dds::InstanceHandle_t& writer, const std::string& robot,
                     std::uint32_t tick, std::uint32_t agent_pid, std::optional<Rejection> content) {
    if (barrier_.closed) return nullptr;
    // Killed or stopped by the schedule: nothing it sends counts until the gate revives it, so that a stopped
    // agent's last gasp cannot make the run depend on the wall clock.
    if (gate_silent(i)) return nullptr;
    CommandSlot& slot = barrier_.slots[i];
    auto reject = [&slot](Rejection why) -> CommandSlot* {
      ++slot.rejected;
      ++slot.rejected_by[static_cast<std::size_t>(why)];
      return nullptr;
    };
    if (robot != world_.robot(i).id) return reject(Rejection::WrongRobot);
    if (content) return reject(*content);
    const std::uint32_t current = barrier_.tick;
    if (tick > current) return reject(Rejection::FutureTick);
    const bool stale = slot.last_tick != kNoTick && tick <= slot.last_tick;
    // One agent per robot: only the owner's commands count, so a second writer can neither drive the robot nor
    // answer the lockstep barrier for it.
    if (!slot.owner.claimed) {
      if (stale) return reject(Rejection::StaleOrDuplicate);
      claim_owner(i, writer, agent_pid);
    } else if (slot.owner.writer != writer) {
      refuse_writer(i, writer, agent_pid);
      return reject(Rejection::NotOwner);
    } else if (stale) {
      // The owner answering its newest tick again is the repair's repeat (repair_readings),
      // not a bad command.
      if (tick == slot.last_tick) {
        ++slot.repeated;
        return nullptr;
      }
      return reject(Rejection::StaleOrDuplicate);
    }
    slot.heard = true;
    slot.last_heard = Clock::now();
    slot.owing_since.reset();
    ++slot.received;
    slot.last_tick = tick;
    if (tick == current) barrier_.round_trip.record(seconds_between(slot.published_at, slot.last_heard));
    if (options_.mode == TimeMode::Lockstep && tick != current) {
      ++slot.late;  // answers an older tick: counted, not applied (its tick's step is done)
      slot.responsive = true;
      return nullptr;
    }
    return &slot;
  }

  // ---- one agent per robot (listener threads, Barrier::mutex held) ------------------------------------------
  void claim_owner(std::size_t i, const dds::InstanceHandle_t& writer, std::uint32_t pid) {
    Ownership& owner = barrier_.slots[i].owner;
    const bool first = !ever_owned(i);
    owner.claimed = true;
    owner.writer = writer;
    owner.pid = pid;
    const eprosima::fastrtps::rtps::GUID_t guid = eprosima::fastrtps::rtps::iHandle2GUID(writer);
    std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), owner.participant.begin());
    owner.refused.clear();
    owners_seen_[i] = true;
    if (first) {
      spdlog::debug("{} is driven by agent pid {}", world_.robot(i).id, pid);
      return;  // the normal start, not an event
    }
    spdlog::info("{} is now driven by agent pid {} (tick {})", world_.robot(i).id, pid, barrier_.tick);
    record_event(barrier_.tick, barrier_.tick * world_.tick_period(), i, "owner", pid);
  }

  void refuse_writer(std::size_t i, const dds::InstanceHandle_t& writer, std::uint32_t pid) {
    Ownership& owner = barrier_.slots[i].owner;
    if (std::find(owner.refused.begin(), owner.refused.end(), writer) != owner.refused.end()) return;
    if (owner.refused.size() == 64) return;  // still counted; the log stays short whatever a rogue does
    owner.refused.push_back(writer);
    spdlog::warn("{}: commands from a second writer (pid {}) rejected: the robot is driven by agent pid {}",
                 world_.robot(i).id, pid, owner.pid);
    record_event(barrier_.tick, barrier_.tick * world_.tick_period(), i, "second_writer_rejected", pid);
  }

  // The owner's writer left or lost its DDS liveliness: the robot is free, and the next valid command claims it
  // (a restarted agent, or the same one once it is alive again). A SIGKILLed agent's writer stays matched and
  // "alive" until its participant's lease ends (docs/wire.md), so update_liveness() also frees the robot of an
  // owner it finds dead.
  void release_owner(std::size_t i, const dds::InstanceHandle_t& writer, const char* how) {
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    if (barrier_.closed) return;
    // Its agent was killed or stopped by the schedule: the owner is released at a tick the schedule fixes
    // (death or restart, update_liveness and pass_fault_gate), not when DDS happens to notice.
    if (gate_silent(i)) return;
    if (barrier_.slots[i].owner.claimed && barrier_.slots[i].owner.writer == writer) release_owner_locked(i, how);
  }

  void release_owner_locked(std::size_t i, const char* how) {
    Ownership& owner = barrier_.slots[i].owner;
    spdlog::info("{}: its agent (pid {}) {}; the next agent to send a valid command drives it", world_.robot(i).id,
                 owner.pid, how);
    record_event(barrier_.tick, barrier_.tick * world_.tick_period(), i, "owner_released", owner.pid);
    owner = Ownership{};
  }

  bool ever_owned(std::size_t i) const { return owners_seen_[i]; }

  // What readings and status say about the owner.
  msg::AgentOwner owner_message(std::size_t i) const {
    const CommandSlot& slot = barrier_.slots[i];
    msg::AgentOwner out;
    if (!slot.owner.claimed) return out;
    out.participant(slot.owner.participant);
    out.pid(slot.owner.pid);
    out.tick(slot.last_tick == kNoTick ? 0 : slot.last_tick);
    return out;
  }

  void mark_answered(std::size_t i, std::uint32_t tick) {
    CommandSlot& slot = barrier_.slots[i];
    slot.has_pending = true;
    slot.pending_tick = tick;
    answer_barrier(i, tick);
  }

  // The barrier half of mark_answered: agent i answered `tick`, whatever then becomes of its command.
  void answer_barrier(std::size_t i, std::uint32_t tick) {
    CommandSlot& slot = barrier_.slots[i];
    if (tick == barrier_.tick && !barrier_.answered_tick[i]) {
      barrier_.answered_tick[i] = true;
      ++barrier_.answered;
      slot.responsive = true;
    }
    notify_if_complete();
  }

  // Wakes the step loop once every agent it waits for has answered, not on every command: with N agents that
  // is one wake-up per tick instead of N (Barrier::mutex held). The count of responsive agents only grows
  // during a tick, so below its value at the tick's start nothing can be complete.
  void notify_if_complete() {
    if (barrier_.answered < barrier_.responsive_floor) return;
    if (barrier_.answered >= responsive_count()) barrier_.arrived.notify_one();
  }

  // A command as DDS hands it over (listener thread). In realtime an impaired link takes it first.
  void on_foot_bot_command(std::size_t i, const msg::FootBotCommand& command, const dds::InstanceHandle_t& writer) {
    if (options_.mode == TimeMode::Realtime && command_links_[i].impaired()) {
      offer_command_realtime(i, CommandSample{command, writer});
      return;
    }
    take_foot_bot_command(i, command, writer);
  }

  void on_eye_bot_command(std::size_t i, const msg::EyeBotCommand& command, const dds::InstanceHandle_t& writer) {
    if (options_.mode == TimeMode::Realtime && command_links_[i].impaired()) {
      offer_command_realtime(i, CommandSample{command, writer});
      return;
    }
    take_eye_bot_command(i, command, writer);
  }

  void take_foot_bot_command(std::size_t i, const msg::FootBotCommand& command, const dds::InstanceHandle_t& writer) {
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    std::optional<Rejection> content;
    if (!finite(command.left_wheel_speed()) || !finite(command.right_wheel_speed())) content = Rejection::NonFinite;
    CommandSlot* slot = admit(i, writer, command.robot().to_string(), command.tick(), command.agent_pid(), content);
    if (slot == nullptr) return;
    if (offer_command_lockstep(i, CommandSample{command, writer})) return;
    slot->foot_bot = to_command_in(command);
    mark_answered(i, command.tick());
  }

  void take_eye_bot_command(std::size_t i, const msg::EyeBotCommand& command, const dds::InstanceHandle_t& writer) {
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    std::optional<Rejection> content;
    if (!finite(command.x()) || !finite(command.y()) || !finite(command.z()) || !finite(command.vx()) ||
        !finite(command.vy()) || !finite(command.yaw())) {
      content = Rejection::NonFinite;
    } else if (command.mode() > msg::FLIGHT_MODE_LAND) {
      content = Rejection::BadMode;  // an octet on the wire is any of 256 values
    }
    CommandSlot* slot = admit(i, writer, command.robot().to_string(), command.tick(), command.agent_pid(), content);
    if (slot == nullptr) return;
    if (offer_command_lockstep(i, CommandSample{command, writer})) return;
    slot->eye_bot = to_command_in(command);
    mark_answered(i, command.tick());
  }

  // ---- the barrier -----------------------------------------------------------------------------------------
  int responsive_count() const {
    int n = 0;
    for (const auto& slot : barrier_.slots) n += slot.responsive ? 1 : 0;
    return n;
  }

  void wait_lockstep(const std::atomic<bool>& stop) {
    // Tick 0's answers also carry each agent's discovery of the world's command reader (matching is
    // asymmetric: the world may see an agent before that agent's writer sees the world), so tick 0 gets the
    // start-up timeout rather than the per-tick deadline.
    const bool first_tick = barrier_.tick == 0;
    // An agent the schedule continued or restarted at this tick is waited for like a starting one: the robot is
    // alive again from this tick whatever the wall time (fault_gate.hpp).
    const std::vector<std::size_t> reviving = gate_reviving();
    const double allowed =
        first_tick || !reviving.empty() ? options_.startup_timeout : scenario_.cosim.tick_deadline;
    const auto started = Clock::now();
    const Clock::time_point deadline =
        started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(allowed));
    Clock::duration repair_after = first_tick ? Clock::duration(kMinRepairDelay) : first_repair_delay();
    auto next_repair = started + repair_after;
    std::unique_lock<std::mutex> lock(barrier_.mutex);
    while (!stop && barrier_.answered < responsive_count()) {
      // The stop flag is set from a signal handler, which cannot notify; wake up now and then to see it.
      const Clock::time_point wake = std::min<Clock::time_point>(
          {deadline, Clock::now() + std::chrono::milliseconds(100), next_repair});
      barrier_.arrived.wait_until(lock, wake);
      if (Clock::now() >= deadline) break;
      if (Clock::now() >= next_repair && barrier_.answered < responsive_count()) {
        lock.unlock();
        repair_readings(first_tick);
        lock.lock();
        repair_after = std::min<Clock::duration>(2 * repair_after, kStartupResendPeriod);
        next_repair = Clock::now() + repair_after;
      }
    }
    if (stop) return;  // the run ends here: the tick is not stepped, so nobody missed it
    for (std::size_t i : reviving) {
      if (!barrier_.answered_tick[i]) {
        fatal_ = world_.robot(i).id + ": its agent, continued or restarted by the fault schedule at tick " +
                 std::to_string(barrier_.tick) + ", did not answer within " +
                 fmt::format("{:g}", options_.startup_timeout) + " s";
        return;
      }
      gate_book_->answered(i);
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

  // Repair (docs/wire.md): readings and commands are best effort, and each carries its tick, so the world knows
  // exactly who has not answered the tick it waits for. Whatever was lost (a reading, a command, or a sample a
  // data-sharing reader that matched after the write never saw: docs/fast-dds-facts.md, "Volatile
  // samples and late matches"), the readings are written again to every agent that owes an answer; an agent that already answered
  // writes the same answer again (robot_agent/node/agent_node.cpp), and that write is seen. The first repair
  // waits twice the previous tick's wall time (at least kMinRepairDelay), so that agents that are merely slow on a
  // loaded host are not written to twice; later ones back off, doubling up to kStartupResendPeriod. Tick 0 has no
  // previous tick: its first repair waits kMinRepairDelay. It is the tick that most often needs one: in 3 of 6
  // runs of the thesis here an agent did not answer tick 0's first write, although agents answer as soon as their
  // command writer matches, so its reader must have matched the world's writer only after that write; tick 0
  // then waited 250 ms, when its repairs began at that period. Step loop, no lock held.
  static constexpr std::chrono::milliseconds kStartupResendPeriod{250};
  static constexpr std::chrono::milliseconds kMinRepairDelay{20};
  Clock::duration first_repair_delay() const {
    const auto previous = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(last_tick_wall_));
    return std::clamp<Clock::duration>(2 * previous, kMinRepairDelay, kStartupResendPeriod);
  }

  void repair_readings(bool first_tick) {
    std::vector<std::size_t> owing;
    {
      std::lock_guard<std::mutex> lock(barrier_.mutex);
      for (std::size_t i = 0; i < barrier_.slots.size(); ++i) {
        if (!barrier_.answered_tick[i] && barrier_.slots[i].responsive) owing.push_back(i);
      }
    }
    for (std::size_t i : owing) {
      if (sensor_links_[i].impaired()) {
        // The link delivered readings this tick (a robot whose readings it dropped or holds owes nothing: the
        // barrier was released for it), and DDS lost them or their answer: write the same delivered sample again.
        if (delivered_[i]) std::visit([this, i](const auto& m) { write_readings(i, m); }, *delivered_[i]);
      } else if (world_.robot(i).kind == RobotKind::FootBot) {
        write_readings(i, foot_bot_msgs_[i]);
      } else {
        write_readings(i, eye_bot_msgs_[i]);
      }
      ++(first_tick ? startup_resends_ : repair_resends_);
    }
  }

  void wait_realtime(const std::atomic<bool>& stop) {
    const Clock::time_point due = realtime_tick_end();
    while (!stop && Clock::now() < due) {
      // The scheduler of spread readings and of the network links: send and deliver whatever is due, then
      // sleep until the next of them or the tick's end.
      const Clock::time_point next_reading = send_due_readings();
      const Clock::time_point next_delivery = deliver_due_realtime();
      std::this_thread::sleep_until(std::min<Clock::time_point>(
          {due, next_reading, next_delivery, Clock::now() + std::chrono::milliseconds(100)}));
    }
    if (stop) return;  // not stepped: nobody missed it
    send_due_readings();
    deliver_due_realtime();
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
    if (options_.mode == TimeMode::Lockstep) release_due_commands_lockstep();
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

  // An agent is dead when it has owed an answer for longer than the liveliness timeout (measured from the
  // readings it did not answer, so a slow world step never counts against it), or as soon as DDS reports its
  // command writer's liveliness lost. A command brings it back.
  void update_liveness() {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    for (std::size_t i = 0; i < barrier_.slots.size(); ++i) {
      if (gate_silent(i)) {
        update_scheduled_liveness(i);
        continue;
      }
      const CommandSlot& slot = barrier_.slots[i];
      const bool silent = slot.owing_since && seconds_between(*slot.owing_since, now) > scenario_.cosim.liveliness_timeout;
      // Lockstep: an answer to this very tick is proof of life, whatever DDS says of the writers' liveliness
      // (after a restart the old writer's loss and the new one's arrival are reported at wall-clock moments).
      const bool answered_now = options_.mode == TimeMode::Lockstep && slot.last_tick == barrier_.tick;
      const bool lost = slot.liveliness_reported && slot.alive_writers == 0 && !answered_now;
      const bool alive = slot.heard && !silent && !lost;
      const bool was_alive = world_.alive(i);
      // A dead owner cannot keep the robot from its replacement (one agent per robot, docs/wire.md).
      if (!alive && slot.owner.claimed) release_owner_locked(i, lost ? "lost its DDS liveliness" : "stopped answering");
      if (alive == was_alive) continue;
      if (!alive && !slot.heard) continue;  // not started yet: the start-up wait covers it
      world_.set_alive(i, alive);
      record_event(world_.tick(), world_.time(), i, alive ? "alive" : "dead");
      if (alive) {
        spdlog::info("{} is back (tick {})", world_.robot(i).id, world_.tick());
      } else {
        spdlog::warn("{} is dead: {} (tick {})", world_.robot(i).id,
                     lost ? "DDS liveliness lost" : "no answer for " + std::to_string(scenario_.cosim.liveliness_timeout) + " s",
                     world_.tick());
      }
    }
  }

  // ---- network impairment (network_link.hpp; semantics in docs/robustness.md) ------------------------------
  // Every robot has a link per direction. Unimpaired links only count. Impaired ones sit between DDS and the
  // rest of the server: readings are offered before they are written, commands after they are taken from DDS.
  //   lockstep: the links' clock is the tick, fractional, and the timing is realtime's with agents that take
  //             no time: readings measured at tick k that arrive at k + a (a = delay / tick period) are handed to
  //             the agent at tick j = floor(k + a), the last publication before they arrive, and its answer
  //             leaves at k + a; a command that arrives at c is applied at the step of tick max(j, ceil(c) - 1),
  //             the first tick boundary at or after c, as realtime applies it. So a delay below one tick in total
  //             costs nothing, as in realtime at that tick rate. Readings not delivered at tick j (lost, or still
  //             in flight) release the barrier for that robot at once: its agent has nothing to answer, and the
  //             robot keeps its previous command. Commands are admitted first (so a duplicate or rogue writer
  //             cannot shift a link's random stream), answer the barrier, and then reach the robot when the link
  //             delivers them, or never. Delivered readings carry the tick they are handed out at (the tick the
  //             agent answers) and the time they were measured at.
  //   realtime: wall seconds; the step loop's wait delivers readings and commands as they fall due.
  void make_network_links() {
    const std::size_t n = world_.robot_count();
    const std::uint64_t seed = scenario_.experiment.random_seed;
    sensor_links_.reserve(n);
    command_links_.reserve(n);
    reading_arrival_.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const scenario::RobotDef& robot = world_.robot(i);
      sensor_links_.emplace_back(robot.sensors_link, link_seed(seed, robot.id, LinkDirection::Sensors),
                                 options_.mode, world_.tick_period());
      command_links_.emplace_back(robot.commands_link, link_seed(seed, robot.id, LinkDirection::Commands),
                                  options_.mode, world_.tick_period());
      if (robot.sensors_link.active() || robot.commands_link.active()) {
        spdlog::debug("{}: impaired link (sensors loss {}, latency {} s; commands loss {}, latency {} s)", robot.id,
                      robot.sensors_link.loss, robot.sensors_link.latency, robot.commands_link.loss,
                      robot.commands_link.latency);
      }
    }
  }

  double realtime_link_now() const { return seconds_between(link_clock_origin_, Clock::now()); }
  double link_now() const {
    return options_.mode == TimeMode::Lockstep ? static_cast<double>(world_.tick()) : realtime_link_now();
  }

  static std::size_t wire_bytes(const SensorsSample& sample) {
    return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::getCdrSerializedSize(m); }, sample);
  }
  static std::size_t wire_bytes(const CommandSample& sample) {
    return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::getCdrSerializedSize(m); },
                      sample.command);
  }

  // Step loop: tick k's readings for robot i, through its sensor link.
  template <class SensorsMsg>
  void send_readings(std::size_t i, const SensorsMsg& out) {
    // Killed or stopped by the schedule: nobody reads them, and a stopped agent must not find a backlog of
    // them when it is continued (what it made of them would depend on the wall clock).
    if (gate_silent(i)) return;
    NetworkLink<SensorsSample>& link = sensor_links_[i];
    if (!link.impaired()) {
      link.pass();
      write_readings(i, out);
      return;
    }
    const double now = link_now();
    link.offer(now, SensorsSample{out}, wire_bytes(SensorsSample{out}));
    if (options_.mode == TimeMode::Realtime) {
      deliver_due_readings(i, now);
      return;
    }
    // Whatever arrives before the next publication is handed out now (see above).
    std::vector<SensorsSample> due;
    std::vector<double> due_times;
    link.take_due(std::nextafter(now + 1.0, now), due, &due_times);
    if (due.empty()) {
      release_barrier(i);
      return;
    }
    // One reading per tick reaches the agent (it answers one tick at a time): the newest of those due. Its
    // answer leaves when it arrived.
    link.note_superseded(due.size() - 1);
    {
      std::lock_guard<std::mutex> lock(barrier_.mutex);
      reading_arrival_[i] = due_times.back();
    }
    SensorsSample& delivered = due.back();
    std::visit([this](auto& m) { m.tick(world_.tick()); }, delivered);
    write_delivered_readings(i, delivered);
  }

  // The DDS write of a robot's readings, direct or out of its link (no Barrier::mutex held).
  void write_readings(std::size_t i, const msg::FootBotSensors& m) {
    mark_published(i);
    foot_bot_writers_[i]->write(m);
  }
  void write_readings(std::size_t i, const msg::EyeBotSensors& m) {
    mark_published(i);
    eye_bot_writers_[i]->write(m);
  }

  // Readings that come out of an impaired link name the robot's owner as it is now, not as it was when they were
  // measured, and from now on the agent owes an answer.
  void write_delivered_readings(std::size_t i, SensorsSample& sample) {
    {
      std::lock_guard<std::mutex> lock(barrier_.mutex);
      CommandSlot& slot = barrier_.slots[i];
      if (!slot.owing_since) slot.owing_since = Clock::now();
    }
    std::visit(
        [this, i](auto& m) {
          m.owner(owners_[i]);
          write_readings(i, m);
        },
        sample);
    if (options_.mode == TimeMode::Lockstep) delivered_[i] = sample;  // what a repair writes again
  }

  void deliver_due_readings(std::size_t i, double now) {
    std::vector<SensorsSample> due;
    sensor_links_[i].take_due(now, due);
    for (SensorsSample& sample : due) write_delivered_readings(i, sample);
  }

  // Lockstep: robot i gets no readings this tick, so the barrier does not wait for its agent.
  void release_barrier(std::size_t i) {
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    if (barrier_.answered_tick[i]) return;
    barrier_.answered_tick[i] = true;
    if (barrier_.slots[i].responsive) ++barrier_.answered;
    notify_if_complete();
  }

  // Lockstep, listener thread, Barrier::mutex held, the command admitted: an impaired link takes it. The agent
  // has answered the barrier either way. False when the link is not impaired (the caller applies it as usual).
  bool offer_command_lockstep(std::size_t i, CommandSample sample) {
    NetworkLink<CommandSample>& link = command_links_[i];
    if (!link.impaired()) {
      link.pass();
      return false;
    }
    if (options_.mode != TimeMode::Lockstep) return false;  // realtime: the link delivered it already
    const auto tick = std::visit([](const auto& m) { return m.tick(); }, sample.command);
    const std::size_t bytes = wire_bytes(sample);
    // It leaves when the readings it answers arrived: tick, or later within the tick behind a sensor delay.
    const double leaves = sensor_links_[i].impaired() ? std::max<double>(tick, reading_arrival_[i]) : tick;
    link.offer(leaves, std::move(sample), bytes);
    answer_barrier(i, tick);
    return true;
  }

  // Lockstep, step loop, Barrier::mutex held: the commands whose link delivers them by this tick; the newest
  // of them is applied, as if it had just arrived.
  void release_due_commands_lockstep() {
    std::vector<CommandSample> due;
    for (std::size_t i = 0; i < command_links_.size(); ++i) {
      if (!command_links_[i].impaired()) continue;
      due.clear();
      // Arrived by the coming tick boundary (tick + 1): applied at this step. The 1e-9 tick keeps a delay that
      // sums to a whole tick in decimal seconds (0.05 s + 0.05 s at 10 Hz) on time despite binary rounding.
      command_links_[i].take_due(static_cast<double>(barrier_.tick) + 1.0 + 1e-9, due);
      if (due.empty()) continue;
      command_links_[i].note_superseded(due.size() - 1);
      CommandSlot& slot = barrier_.slots[i];
      std::visit(
          [&slot](const auto& m) {
            if constexpr (std::is_same_v<std::decay_t<decltype(m)>, msg::FootBotCommand>) {
              slot.foot_bot = to_command_in(m);
            } else {
              slot.eye_bot = to_command_in(m);
            }
            slot.pending_tick = m.tick();
          },
          due.back().command);
      slot.has_pending = true;
    }
  }

  // Realtime, listener thread: the command enters robot i's link; what is due already goes on at once.
  void offer_command_realtime(std::size_t i, CommandSample sample) {
    std::vector<CommandSample> due;
    {
      std::lock_guard<std::mutex> lock(barrier_.mutex);
      if (barrier_.closed) return;
      const double now = realtime_link_now();
      const std::size_t bytes = wire_bytes(sample);
      command_links_[i].offer(now, std::move(sample), bytes);
      command_links_[i].take_due(now, due);
    }
    for (const CommandSample& s : due) take_command(i, s);
  }

  void take_command(std::size_t i, const CommandSample& sample) {
    std::visit(
        [&](const auto& m) {
          if constexpr (std::is_same_v<std::decay_t<decltype(m)>, msg::FootBotCommand>) {
            take_foot_bot_command(i, m, sample.writer);
          } else {
            take_eye_bot_command(i, m, sample.writer);
          }
        },
        sample.command);
  }

  // Realtime, step loop: delivers every reading and command that is due, and says when the next one will be.
  Clock::time_point deliver_due_realtime() {
    const double now = realtime_link_now();
    double next = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < sensor_links_.size(); ++i) {
      if (!sensor_links_[i].impaired()) continue;
      deliver_due_readings(i, now);
      next = std::min(next, sensor_links_[i].next_due());
    }
    std::vector<std::pair<std::size_t, CommandSample>> commands;
    {
      std::lock_guard<std::mutex> lock(barrier_.mutex);
      std::vector<CommandSample> due;
      for (std::size_t i = 0; i < command_links_.size(); ++i) {
        if (!command_links_[i].impaired()) continue;
        due.clear();
        command_links_[i].take_due(now, due);
        for (CommandSample& s : due) commands.emplace_back(i, std::move(s));
        next = std::min(next, command_links_[i].next_due());
      }
    }
    for (const auto& [i, s] : commands) take_command(i, s);
    const double wait = std::min(next - now, 3600.0);
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::max(wait, 0.0)));
  }

  static nlohmann::json link_json(const LinkReport& r) {
    return {{"impaired", r.params.active()},
            {"latency", r.params.latency},
            {"jitter", r.params.jitter},
            {"loss", r.params.loss},
            {"bandwidth", r.params.bandwidth},
            {"reorder", r.params.reorder},
            {"sent", r.stats.sent},
            {"delivered", r.stats.delivered},
            {"dropped", r.stats.dropped},
            {"delayed", r.stats.delayed},
            {"reordered", r.stats.reordered},
            {"superseded", r.superseded},
            {"in_flight", r.queued},
            {"mean_added_delay", r.mean_added_delay()}};
  }

  // Barrier::mutex held (command links).
  nlohmann::json network_json(std::size_t i) const {
    return {{"sensors", link_json(sensor_links_[i].report())}, {"commands", link_json(command_links_[i].report())}};
  }

  // Barrier::mutex held. Sums over robots; mean_added_delay weighted by deliveries.
  nlohmann::json network_totals_json() const {
    nlohmann::json out;
    for (const LinkDirection direction : {LinkDirection::Sensors, LinkDirection::Commands}) {
      std::uint64_t sent = 0, delivered = 0, dropped = 0, delayed = 0, reordered = 0, superseded = 0;
      std::size_t in_flight = 0;
      double added_delay = 0;
      for (std::size_t i = 0; i < world_.robot_count(); ++i) {
        const LinkReport r = direction == LinkDirection::Sensors ? sensor_links_[i].report()
                                                                 : command_links_[i].report();
        sent += r.stats.sent;
        delivered += r.stats.delivered;
        dropped += r.stats.dropped;
        delayed += r.stats.delayed;
        reordered += r.stats.reordered;
        superseded += r.superseded;
        in_flight += r.queued;
        added_delay += r.stats.added_delay;
      }
      out[to_string(direction)] = {{"sent", sent},           {"delivered", delivered},
                                   {"dropped", dropped},     {"delayed", delayed},
                                   {"reordered", reordered}, {"superseded", superseded},
                                   {"in_flight", in_flight},
                                   {"mean_added_delay", delivered > 0 ? added_delay / delivered : 0.0}};
    }
    return out;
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

  // The start-up status (see wait_for_agents): tick 0, alive = connected.
  void publish_startup_status(const std::vector<bool>& matched) {
    msg::WorldStatus status;
    status.robots(static_cast<std::uint32_t>(world_.robot_count()));
    status.finished(false);
    status.robot_status().resize(std::min<std::size_t>(matched.size(), 1024));
    std::uint32_t connected = 0;
    for (std::size_t i = 0; i < matched.size(); ++i) {
      connected += matched[i] ? 1 : 0;
      if (i >= status.robot_status().size()) continue;
      status.robot_status()[i].robot(world_.robot(i).id);
      status.robot_status()[i].alive(matched[i]);
    }
    status.alive(connected);
    status_writer_->write(status);
  }

  void maybe_publish_status(bool finished) {
    const auto now = Clock::now();
    // Tick 1's status goes out at once: it tells `swarm run` that tick 0 was answered, the run has started.
    if (!finished && world_.tick() != 1 && seconds_between(last_status_, now) < options_.status_period) return;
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
      rs.owner(owner_message(i));
    }
    for (std::size_t i = 0; i < world_.robot_count(); ++i) alive += world_.alive(i) ? 1 : 0;
    status.alive(alive);
    status_writer_->write(status);
  }

  static nlohmann::json latency_json(const LatencyHistogram& h) {
    return {{"count", h.count()}, {"mean", h.mean() * 1e3}, {"p50", h.quantile(0.5) * 1e3},
            {"p99", h.quantile(0.99) * 1e3}, {"max", h.max() * 1e3}};
  }

  static nlohmann::json rejections(const CommandSlot& slot) {
    nlohmann::json out = nlohmann::json::object();
    for (std::size_t r = 0; r < kRejections; ++r) out[kRejectionNames[r]] = slot.rejected_by[r];
    return out;
  }

  void record_event(std::uint32_t tick, double time, std::size_t robot, const char* what,
                    std::optional<std::uint32_t> pid = std::nullopt) {
    events_.push_back(Event{tick, time, robot, what, pid});
  }

  nlohmann::json events_json() const {
    nlohmann::json out = nlohmann::json::array();
    for (const Event& e : events_) {
      nlohmann::json event{{"tick", e.tick}, {"time", e.time}, {"robot", world_.robot(e.robot).id}, {"event", e.what}};
      if (e.pid) event["pid"] = *e.pid;
      out.push_back(std::move(event));
    }
    return out;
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
    result["tick_wall_ms"] = latency_json(tick_wall_);
    // Realtime: the share of the tick the readings were spread over (0: all at the tick's start).
    result["reading_spread"] = options_.mode == TimeMode::Realtime ? scenario_.cosim.reading_spread : 0.0;
    result["reading_offset_ms"] = latency_json(reading_offset_);
    result["startup_resends"] = startup_resends_;
    result["repair_resends"] = repair_resends_;
    // Unix time the step loop ended: with first_tick_answered_epoch_s it brackets the ticks after tick 0, for a
    // harness that measures CPU time and context switches over the ticks alone.
    result["run_end_epoch_s"] = end_epoch_;
    // Start-up, wall seconds from the world's run start (its participant exists, the scenario is loaded):
    // every agent matched both ways, then tick 0 answered by all. The epoch time lets a harness that knows when
    // it launched `swarm run` compute the whole start-up.
    result["startup"] = {{"all_matched_s", startup_.all_matched},
                         {"first_tick_answered_s", startup_.first_tick_answered},
                         {"first_tick_answered_epoch_s", startup_.first_tick_answered_epoch}};
    nlohmann::json robots = nlohmann::json::array();
    std::lock_guard<std::mutex> lock(barrier_.mutex);
    result["round_trip_ms"] = latency_json(barrier_.round_trip);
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
                        {"commands_repeated", slot.repeated},
                        {"commands_rejected", slot.rejected},
                        {"commands_rejected_by", rejections(slot)},
                        {"owner_pid", slot.owner.claimed ? slot.owner.pid : 0}});
      robots.back()["network"] = network_json(i);
    }
    result["robots"] = robots;
    result["network"] = network_totals_json();
    result["events"] = events_json();
    std::ofstream(options_.out_dir + "/world_result.json") << result.dump(2) << "\n";
  }

  const scenario::Scenario& scenario_;
  ServerOptions options_;
  World world_;
  Barrier barrier_;                // outlives the readers whose listeners fill it
  std::vector<NetworkLink<SensorsSample>> sensor_links_;   // per robot; step loop only
  std::vector<NetworkLink<CommandSample>> command_links_;  // per robot; under Barrier::mutex
  std::vector<double> reading_arrival_;  // lockstep, per robot: when its newest delivered readings arrived, in
                                         // ticks; under Barrier::mutex
  const Clock::time_point link_clock_origin_ = Clock::now();  // realtime links' clock
  // Also filled by the listeners (under Barrier::mutex), so also declared before the readers: agents leaving at
  // shutdown still call them while the readers are being destroyed.
  std::vector<bool> owners_seen_;  // the robot has had an owner
  // The fault gate (make_fault_gate): its book (changed by the step loop under Barrier::mutex), and the
  // orchestrator's newest answer, filled by the reader's listener.
  std::optional<FaultGateBook> gate_book_;
  std::mutex gate_mutex_;
  std::condition_variable gate_answered_;
  std::optional<msg::FaultGateDone> gate_done_;
  std::optional<std::string> fatal_;  // why the run failed (step loop only)
  // What happened to the robots (world_result.json "events"), kept as plain values until the result is written:
  // a long chaos run records four per kill and restart, and as nlohmann::json objects they took 640 bytes each
  // (most of the world's memory growth in a 30-minute soak, docs/robustness.md), as these about 40.
  struct Event {
    std::uint32_t tick = 0;
    double time = 0;
    std::size_t robot = 0;
    const char* what = "";  // a string literal
    std::optional<std::uint32_t> pid;
  };
  std::vector<Event> events_;
  wire::Participant participant_;  // declared before the readers and writers it owns
  std::vector<std::unique_ptr<FootBotSensorsWriter>> foot_bot_writers_;
  std::vector<std::unique_ptr<EyeBotSensorsWriter>> eye_bot_writers_;
  std::vector<std::unique_ptr<FootBotCommandReader>> foot_bot_readers_;
  std::vector<std::unique_ptr<EyeBotCommandReader>> eye_bot_readers_;
  std::unique_ptr<StatusWriter> status_writer_;
  std::unique_ptr<FaultGateWriter> gate_writer_;          // lockstep with scheduled faults and --fault-gate
  std::unique_ptr<FaultGateDoneReader> gate_done_reader_;
  // The readings of the current tick and how far they are out (realtime spreads them, reading_spread).
  std::size_t next_reading_ = 0;
  Clock::time_point readings_base_;
  Clock::duration reading_window_ = Clock::duration::zero();
  std::vector<msg::FootBotSensors> foot_bot_msgs_;
  std::vector<msg::AgentOwner> owners_;  // per robot, as the readings of the current tick name them
  std::vector<msg::EyeBotSensors> eye_bot_msgs_;

  Clock::time_point start_{}, last_status_{};
  std::uint32_t last_status_tick_ = 0;
  double wall_seconds_ = 0;
  double wait_ms_total_ = 0;
  LatencyHistogram tick_wall_;  // publish to status, per tick (main thread only)
  LatencyHistogram reading_offset_;  // per reading: how far into its tick's publication it left (main thread)
  std::uint64_t startup_resends_ = 0;  // tick-0 readings written again (repair_readings)
  std::uint64_t repair_resends_ = 0;   // readings of later ticks written again (repair_readings)
  std::vector<std::optional<SensorsSample>> delivered_;  // lockstep: the newest readings an impaired link delivered
  double last_tick_wall_ = 0;          // s, the previous tick's wall time, publish to status
  double end_epoch_ = 0;               // Unix time the step loop ended
  struct {
    double all_matched = 0, first_tick_answered = 0, first_tick_answered_epoch = 0;
  } startup_;
  std::uint64_t missed_total_ = 0;
  StepProfile profile_sum_;
  std::uint64_t profiled_ticks_ = 0;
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
