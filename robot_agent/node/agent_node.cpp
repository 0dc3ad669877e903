#include "robot_agent/node/agent_node.hpp"

#include <spdlog/spdlog.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <optional>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/topics.hpp"
#include "robot_agent/node/readings_filter.hpp"

namespace swarm::agent {
namespace {

namespace msg = swarm_msgs::msg;
using Clock = std::chrono::steady_clock;

// Wakes the agent's main thread from a Fast DDS thread: its command writer matched, or the robot was lost.
class Wakeup {
 public:
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      woken_ = true;
    }
    ready_.notify_one();
  }
  // Waits up to `timeout` for a notify(); the main thread also wakes to see a stop request and the world's silence.
  void wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait_for(lock, timeout, [this] { return woken_; });
    woken_ = false;
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  bool woken_ = false;
};

std::vector<RabReading> to_readings(const std::vector<msg::RabPacket>& packets) {
  std::vector<RabReading> out(packets.size());
  for (std::size_t i = 0; i < packets.size(); ++i) {
    out[i].range = packets[i].range();
    out[i].horizontal_bearing = packets[i].horizontal_bearing();
    out[i].vertical_bearing = packets[i].vertical_bearing();
    out[i].data = packets[i].data();
  }
  return out;
}

std::array<std::uint8_t, 36> to_wire(const std::array<Rgb, kLeds>& leds) {
  std::array<std::uint8_t, 36> out{};
  for (std::size_t i = 0; i < kLeds; ++i) {
    out[3 * i] = leds[i].r;
    out[3 * i + 1] = leds[i].g;
    out[3 * i + 2] = leds[i].b;
  }
  return out;
}

FootBotReadings to_readings(const msg::FootBotSensors& in) {
  FootBotReadings out;
  out.tick = in.tick();
  out.time = in.time();
  out.pose = Pose2{in.x(), in.y(), in.yaw()};
  for (std::size_t s = 0; s < kProximitySensors; ++s) {
    out.proximity[s].value = in.proximity()[s];
    out.proximity[s].angle = in.proximity_angle()[s];
  }
  for (std::size_t g = 0; g < kGroundSensors; ++g) out.ground[g] = in.ground()[g];
  out.rab = to_readings(in.rab());
  return out;
}

FlightState to_flight_state(std::uint8_t state) {
  switch (state) {
    case msg::FLIGHT_STATE_TAKING_OFF: return FlightState::TakingOff;
    case msg::FLIGHT_STATE_FLYING: return FlightState::Flying;
    case msg::FLIGHT_STATE_LANDING: return FlightState::Landing;
    case msg::FLIGHT_STATE_LANDED:
    default: return FlightState::Landed;
  }
}

std::uint8_t to_wire(FlightMode mode) {
  switch (mode) {
    case FlightMode::GoTo: return msg::FLIGHT_MODE_GO_TO;
    case FlightMode::Velocity: return msg::FLIGHT_MODE_VELOCITY;
    case FlightMode::Land: return msg::FLIGHT_MODE_LAND;
    case FlightMode::Hold:
    default: return msg::FLIGHT_MODE_HOLD;
  }
}

EyeBotReadings to_readings(const msg::EyeBotSensors& in) {
  EyeBotReadings out;
  out.tick = in.tick();
  out.time = in.time();
  out.x = in.x();
  out.y = in.y();
  out.z = in.z();
  out.yaw = in.yaw();
  out.altitude = in.altitude();
  out.flight_state = to_flight_state(in.flight_state());
  out.rab = to_readings(in.rab());
  return out;
}

msg::FootBotCommand to_command(const std::string& robot, std::uint32_t tick, const FootBotActions& actions) {
  msg::FootBotCommand out;
  out.agent_pid(static_cast<std::uint32_t>(::getpid()));
  out.robot(robot);
  out.tick(tick);
  out.left_wheel_speed(actions.left_wheel_speed);
  out.right_wheel_speed(actions.right_wheel_speed);
  out.rab_data(actions.rab_data);
  out.led_rgb(to_wire(actions.leds));
  return out;
}

msg::EyeBotCommand to_command(const std::string& robot, std::uint32_t tick, const EyeBotActions& actions) {
  msg::EyeBotCommand out;
  out.agent_pid(static_cast<std::uint32_t>(::getpid()));
  out.robot(robot);
  out.tick(tick);
  out.mode(to_wire(actions.mode));
  out.x(actions.x);
  out.y(actions.y);
  out.z(actions.z);
  out.vx(actions.vx);
  out.vy(actions.vy);
  out.yaw(actions.yaw);
  out.rab_data(actions.rab_data);
  out.led_rgb(to_wire(actions.leds));
  return out;
}

// One agent per robot (docs/wire.md): every readings sample names the agent whose commands the world applies.
// Another agent named there may still be a dead one whose writer's liveliness lease has not run out (this agent
// was just restarted after a kill); so this one keeps answering until it sees that owner answer a newer tick.
// Then the owner is alive, and this agent is the duplicate.
class OwnerWatch {
 public:
  using Participant = std::array<std::uint8_t, 12>;
  explicit OwnerWatch(const Participant& self) : self_(self) {}

  // The pid of the live owner once this agent has lost the robot to it.
  std::optional<std::uint32_t> lost_to(const msg::AgentOwner& owner) {
    const bool nobody = std::all_of(owner.participant().begin(), owner.participant().end(),
                                    [](std::uint8_t b) { return b == 0; });
    if (nobody || owner.participant() == self_) {
      foreign_.reset();
      return std::nullopt;
    }
    if (!foreign_ || foreign_->participant != owner.participant()) {
      foreign_ = Foreign{owner.participant(), owner.tick()};
      return std::nullopt;
    }
    if (owner.tick() != foreign_->tick) return owner.pid();
    return std::nullopt;
  }
  // Another agent is named as the owner, not yet seen to be alive.
  bool contested() const { return foreign_.has_value(); }

 private:
  struct Foreign {
    Participant participant;
    std::uint32_t tick;  // the owner's newest answered tick when it was first seen
  };
  Participant self_;
  std::optional<Foreign> foreign_;
};

OwnerWatch::Participant guid_prefix(const wire::Participant& participant) {
  OwnerWatch::Participant out{};
  const auto& prefix = participant.raw()->guid().guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), out.begin());
  return out;
}

WriterGuid writer_of(const eprosima::fastdds::dds::SampleInfo& info) {
  WriterGuid out{};
  const auto& guid = info.sample_identity.writer_guid();
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), out.begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), out.begin() + 12);
  return out;
}

const char* why(ReadingDrop drop) {
  return drop == ReadingDrop::WrongToken ? "its participant does not announce this run's token"
                                         : "not the writer this agent is attached to";
}

// The final log line and the report (--report): what the agent answered, took and ignored.
void report(const AgentOptions& options, std::uint64_t answered, const ReadingsFilter& filter) {
  const ReadingsFilter::Counts counts = filter.counts();
  spdlog::info("{}: stopping after {} commands; readings taken {}, ignored {} ({} wrong_token, {} not_attached)",
               options.robot_id, answered, counts.taken, counts.ignored(), counts.wrong_token, counts.not_attached);
  if (options.report_path.empty()) return;
  const nlohmann::json out = {
      {"robot", options.robot_id},
      {"run_token", options.run_token ? nlohmann::json(wire::format_run_token(*options.run_token)) : nlohmann::json()},
      {"commands", answered},
      {"readings_taken", counts.taken},
      {"readings_ignored", counts.ignored()},
      {"readings_ignored_by", {{"wrong_token", counts.wrong_token}, {"not_attached", counts.not_attached}}}};
  // Written beside, then renamed: whoever reads it sees a whole report or none.
  const std::string partial = options.report_path + ".partial";
  {
    std::ofstream file(partial);
    file << out.dump(2) << "\n";
    if (!file) {
      spdlog::error("{}: cannot write the report {}", options.robot_id, partial);
      return;
    }
  }
  if (std::rename(partial.c_str(), options.report_path.c_str()) != 0) {
    spdlog::error("{}: cannot write the report {}", options.robot_id, options.report_path);
  }
}

// One robot's answers, the same for both kinds: a reading in, the controller stepped, the answer written with the
// reading's tick. The reader's listener thread calls answer() for every reading it takes, so a reading costs one
// wake-up (the transport's receive thread) instead of two (that one, then a control thread's): this was tried three
// times while the default transport had shared memory, and reverted each time, because a faster writer made the
// world's shared-memory lock defect (docs/robustness.md) likelier; over UDPv4 no process holds a lock another waits
// on. The main thread only replays a reading taken before the command writer matched, notices the world's
// silence, and ends the loop.
template <class SensorsMsg, class CommandMsg, class Controller, class Commands>
class Responder {
 public:
  Responder(const AgentOptions& options, Controller& controller, Commands& commands, OwnerWatch& owner,
            Wakeup& wakeup)
      : options_(options), controller_(controller), commands_(commands), owner_(owner), wakeup_(wakeup) {}

  // On the reader's listener thread; `now` is when the reading was taken.
  void answer(const SensorsMsg& sample, Clock::time_point now) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_reading_ = now;
    if (world_lost_) {
      world_lost_ = false;
      spdlog::info("{}: readings again at tick {}", options_.robot_id, sample.tick());
    }
    answer_locked(sample);
  }
  // On the main thread: answers the reading that came before the world could hear this agent, once it can.
  void answer_unheard() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!unheard_ || commands_.matched() == 0) return;
    const SensorsMsg sample = std::move(*unheard_);
    unheard_.reset();
    answer_locked(sample);
  }
  // On the main thread: says once when the world has been silent for the agent's world timeout.
  void check_world() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (last_tick_ && !world_lost_ &&
        std::chrono::duration<double>(Clock::now() - last_reading_).count() > options_.world_timeout) {
      world_lost_ = true;
      spdlog::warn("{}: no readings for {:.1f} s; waiting for the world to come back", options_.robot_id,
                   options_.world_timeout);
    }
  }
  bool lost_robot() const { return lost_robot_.load(); }
  std::uint64_t answered() const { return answered_.load(); }

 private:
  void answer_locked(const SensorsMsg& sample) {
    if (lost_robot_) return;
    if (commands_.matched() == 0) {
      // Discovery matches each direction on its own: readings can come before this agent's command writer has
      // found the world's reader, and an answer written then would reach nobody (volatile). The newest such
      // reading is kept and answered as soon as the writer matches (the writer's callback wakes the main
      // thread), rather than when a lockstep world writes it again (repair_readings in world_server.cpp).
      if (!unheard_) {
        spdlog::debug("{}: readings at tick {} before the world can hear this agent; answered once it can",
                      options_.robot_id, sample.tick());
      }
      unheard_ = sample;
      return;
    }
    unheard_.reset();
    const bool was_contested = owner_.contested();
    if (const auto winner = owner_.lost_to(sample.owner())) {
      spdlog::error("another agent owns {} (pid {}); exiting", options_.robot_id, *winner);
      lost_robot_ = true;
      wakeup_.notify();
      return;
    }
    if (owner_.contested() && !was_contested) {
      spdlog::info("{}: the world takes commands from agent pid {}; answering until it is seen alive",
                   options_.robot_id, sample.owner().pid());
    }
    if (last_tick_ && sample.tick() == *last_tick_) {
      // The world wrote this tick again: it has not seen the answer (the repair of world_server.cpp).
      // Write the same answer again; a repeated answer changes nothing at the world.
      if (last_command_) commands_.write(*last_command_);
      return;
    }
    if (last_tick_ && sample.time() < last_time_) {
      spdlog::info("{}: the world restarted (tick {} after {})", options_.robot_id, sample.tick(), *last_tick_);
    }
    last_tick_ = sample.tick();
    last_time_ = sample.time();
    const auto actions = controller_.step(to_readings(sample));
    last_command_ = to_command(options_.robot_id, sample.tick(), actions);
    commands_.write(*last_command_);
    ++answered_;
  }

  const AgentOptions& options_;
  Controller& controller_;
  Commands& commands_;
  OwnerWatch& owner_;
  Wakeup& wakeup_;
  std::mutex mutex_;  // one answer at a time: the listener's, or the main thread's replay
  std::optional<std::uint32_t> last_tick_;
  double last_time_ = -1;
  Clock::time_point last_reading_ = Clock::now();
  bool world_lost_ = false;
  std::optional<CommandMsg> last_command_;  // the answer to last_tick_
  std::optional<SensorsMsg> unheard_;       // the newest reading that came before the world could hear this agent
  std::atomic<bool> lost_robot_{false};
  std::atomic<std::uint64_t> answered_{0};
};

template <class SensorsMsg, class SensorsType, class CommandMsg, class CommandType, class Controller>
int control_loop(const AgentOptions& options, Controller& controller, const std::atomic<bool>& stop) {
  using Commands = wire::Writer<CommandMsg, CommandType>;
  // Declared before the participant, whose Fast DDS threads call into them until the participant is gone.
  ReadingsFilter filter(options.run_token, std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(options.world_timeout)));
  Wakeup wakeup;
  wire::ParticipantOptions participant_options{options.domain, "swarm_agent_" + options.robot_id};
  participant_options.on_participant = [&filter](const wire::ParticipantAnnouncement& announced) {
    if (announced.status == wire::ParticipantAnnouncement::Status::Left) {
      filter.participant_left(announced.guid_prefix);
    } else {
      filter.participant_announced(announced.guid_prefix, wire::run_token_from_user_data(announced.user_data));
    }
  };
  wire::Participant participant(participant_options);
  // A reading taken before the world could hear this agent is answered once it can (Responder).
  Commands commands(participant, wire::command_topic(options.robot_id), wire::command_writer_qos(),
                    [&wakeup](int matched) { if (matched > 0) wakeup.notify(); });
  OwnerWatch owner(guid_prefix(participant));
  // Before the reader, whose listener calls it: destroyed after the reader is.
  Responder<SensorsMsg, CommandMsg, Controller, Commands> responder(options, controller, commands, owner, wakeup);
  // Only the readings of the writer the filter is attached to are answered (docs/wire.md, "Whose readings an
  // agent takes"); the first dropped sample of each other writer is logged, all are counted.
  typename wire::Reader<SensorsMsg, SensorsType>::WriterAware hooks;
  hooks.on_sample = [&](const SensorsMsg& sample, const eprosima::fastdds::dds::SampleInfo& info) {
    const WriterGuid writer = writer_of(info);
    const auto now = Clock::now();
    const ReadingsFilter::Verdict verdict = filter.judge(writer, now);
    if (verdict.drop == ReadingDrop::None) {
      if (verdict.attached) {
        spdlog::info("{}: taking readings from writer {} (tick {})", options.robot_id, to_string(writer),
                     sample.tick());
      }
      responder.answer(sample, now);
    } else if (verdict.first_from_writer) {
      spdlog::warn("{}: ignoring readings from writer {}: {} (its tick {})", options.robot_id, to_string(writer),
                   why(verdict.drop), sample.tick());
    }
  };
  hooks.on_writer_left = [&filter](const eprosima::fastdds::dds::InstanceHandle_t& writer) {
    WriterGuid guid{};
    for (std::size_t i = 0; i < guid.size(); ++i) guid[i] = writer.value[i];
    filter.writer_left(guid);
  };
  wire::Reader<SensorsMsg, SensorsType> sensors(participant, wire::sensors_topic(options.robot_id),
                                                wire::sensors_reader_qos(), std::move(hooks));
  spdlog::info("{}: controller '{}' ready", options.robot_id, options.controller);

  while (!stop && !responder.lost_robot()) {
    wakeup.wait(std::chrono::milliseconds(100));
    responder.answer_unheard();
    responder.check_world();
  }
  if (responder.lost_robot()) {
    // It answered at least one tick while contesting, with its writer matched, so the world heard it and reports
    // a second writer. Under SWARM_DELIVERY=reliable, the answer may still be waiting for a repair: let it be
    // acknowledged before the writer goes away (best effort returns at once).
    commands.wait_for_acknowledgments(std::chrono::seconds(1));
    report(options, responder.answered(), filter);
    return kExitAnotherAgentOwnsRobot;
  }
  report(options, responder.answered(), filter);
  return 0;
}

}  // namespace

std::uint64_t robot_seed(std::uint64_t scenario_seed, const std::string& robot_id) {
  std::uint64_t hash = 14695981039346656037ULL;
  for (unsigned char c : robot_id) hash = (hash ^ c) * 1099511628211ULL;
  std::uint64_t z = scenario_seed ^ hash;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

int run_agent(const AgentOptions& options, const std::atomic<bool>& stop) {
  const ControllerInfo* info = find_controller(options.controller);
  if (info == nullptr) throw ParameterError("unknown controller '" + options.controller + "'");
  ControllerContext context;
  context.robot_id = options.robot_id;
  context.seed = robot_seed(options.seed, options.robot_id);
  context.tick_period = options.tick_period;
  if (info->kind == Kind::FootBot) {
    auto controller = info->make_foot_bot(options.params, context);
    return control_loop<msg::FootBotSensors, msg::FootBotSensorsPubSubType, msg::FootBotCommand,
                        msg::FootBotCommandPubSubType>(options, *controller, stop);
  }
  auto controller = info->make_eye_bot(options.params, context);
  return control_loop<msg::EyeBotSensors, msg::EyeBotSensorsPubSubType, msg::EyeBotCommand,
                      msg::EyeBotCommandPubSubType>(options, *controller, stop);
}

}  // namespace swarm::agent
