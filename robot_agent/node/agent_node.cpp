#include "robot_agent/node/agent_node.hpp"

#include <spdlog/spdlog.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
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

// The newest readings sample, handed from the DDS listener thread to the control loop.
template <class Sample>
class Mailbox {
 public:
  void put(const Sample& sample) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      latest_ = sample;
    }
    ready_.notify_one();
  }
  // Ends the current or next take() early, with or without a sample.
  void wake() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      woken_ = true;
    }
    ready_.notify_one();
  }
  // Waits up to `timeout` for a sample; the control loop also needs to wake to see a stop request.
  std::optional<Sample> take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait_for(lock, timeout, [this] { return latest_.has_value() || woken_; });
    woken_ = false;
    std::optional<Sample> out;
    out.swap(latest_);
    return out;
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<Sample> latest_;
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

// The control loop, the same for both kinds: wait for readings, step the controller, answer with the tick.
// It runs in its own thread, not in the DDS listener, and the listener only copies. Stepping inside the listener
// saves a wake-up per tick (measured: about 15 % more lockstep ticks/s at 100 agents); it was tried three times
// and reverted each time after the test that SIGKILLs an owner agent
// (DuplicateAgent.ReplacementWaitsOutTheKilledOwnerThenTakesTheRobotOver) failed:
// - the replacement never took the robot over: the test's own fault, since fixed (its lockstep run ended before
//   the world's 8 s liveliness timeout freed the robot, once agents or the host were fast enough);
// - twice, the world aborted on a Fast DDS interprocess lock timeout right after the kill: a kill that lands
//   while the agent holds a shared-memory lock it shares with the world (docs/robustness.md, known defect). Its
//   chance grows with the rate of command writes, and a faster loop writes more often: 1 of 3 runs (2026-12-17)
//   against none seen with this design. So the short callback stays while that defect is there.
template <class SensorsMsg, class SensorsType, class CommandMsg, class CommandType, class Controller>
int control_loop(const AgentOptions& options, Controller& controller, const std::atomic<bool>& stop) {
  // Declared before the participant, whose Fast DDS threads call into it until the participant is gone.
  ReadingsFilter filter(options.run_token, std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(options.world_timeout)));
  Mailbox<SensorsMsg> mailbox;
  wire::ParticipantOptions participant_options{options.domain, "swarm_agent_" + options.robot_id};
  participant_options.on_participant = [&filter](const wire::ParticipantAnnouncement& announced) {
    if (announced.status == wire::ParticipantAnnouncement::Status::Left) {
      filter.participant_left(announced.guid_prefix);
    } else {
      filter.participant_announced(announced.guid_prefix, wire::run_token_from_user_data(announced.user_data));
    }
  };
  wire::Participant participant(participant_options);
  // A reading taken before the world could hear this agent is answered once it can (below).
  wire::Writer<CommandMsg, CommandType> commands(participant, wire::command_topic(options.robot_id),
                                                 wire::command_writer_qos(),
                                                 [&mailbox](int matched) { if (matched > 0) mailbox.wake(); });
  // Only the readings of the writer the filter is attached to reach the control loop (docs/wire.md, "Whose
  // readings an agent takes"); the first dropped sample of each other writer is logged, all are counted.
  typename wire::Reader<SensorsMsg, SensorsType>::WriterAware hooks;
  hooks.on_sample = [&](const SensorsMsg& sample, const eprosima::fastdds::dds::SampleInfo& info) {
    const WriterGuid writer = writer_of(info);
    const ReadingsFilter::Verdict verdict = filter.judge(writer, Clock::now());
    if (verdict.drop == ReadingDrop::None) {
      if (verdict.attached) {
        spdlog::info("{}: taking readings from writer {} (tick {})", options.robot_id, to_string(writer),
                     sample.tick());
      }
      mailbox.put(sample);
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
  OwnerWatch owner(guid_prefix(participant));

  std::optional<std::uint32_t> last_tick;
  double last_time = -1;
  auto last_reading = Clock::now();
  bool world_lost = false;
  std::uint64_t answered = 0;
  std::optional<CommandMsg> last_command;  // the answer to last_tick
  std::optional<SensorsMsg> unheard;  // the newest reading that came before the world could hear this agent
  while (!stop) {
    std::optional<SensorsMsg> sample = mailbox.take(std::chrono::milliseconds(100));
    if (!sample && unheard && commands.matched() > 0) sample.swap(unheard);
    if (!sample) {
      if (last_tick && !world_lost &&
          std::chrono::duration<double>(Clock::now() - last_reading).count() > options.world_timeout) {
        world_lost = true;
        spdlog::warn("{}: no readings for {:.1f} s; waiting for the world to come back", options.robot_id,
                     options.world_timeout);
      }
      continue;
    }
    last_reading = Clock::now();
    if (world_lost) {
      world_lost = false;
      spdlog::info("{}: readings again at tick {}", options.robot_id, sample->tick());
    }
    if (commands.matched() == 0) {
      // Discovery matches each direction on its own: readings can come before this agent's command writer has
      // found the world's reader, and an answer written then would reach nobody (volatile). The newest such
      // reading is kept and answered as soon as the writer matches (the writer's callback wakes the mailbox),
      // rather than when a lockstep world writes it again (repair_readings in world_server.cpp).
      if (!unheard) {
        spdlog::debug("{}: readings at tick {} before the world can hear this agent; answered once it can",
                      options.robot_id, sample->tick());
      }
      unheard = std::move(sample);
      continue;
    }
    unheard.reset();
    const bool was_contested = owner.contested();
    if (const auto winner = owner.lost_to(sample->owner())) {
      spdlog::error("another agent owns {} (pid {}); exiting", options.robot_id, *winner);
      // It answered at least one tick while contesting, with its writer matched, so the world heard it and
      // reports a second writer. Under SWARM_DELIVERY=reliable, the answer may still be waiting for a repair:
      // let it be acknowledged before the writer goes away (best effort returns at once).
      commands.wait_for_acknowledgments(std::chrono::seconds(1));
      report(options, answered, filter);
      return kExitAnotherAgentOwnsRobot;
    }
    if (owner.contested() && !was_contested) {
      spdlog::info("{}: the world takes commands from agent pid {}; answering until it is seen alive",
                   options.robot_id, sample->owner().pid());
    }
    if (last_tick && sample->tick() == *last_tick) {
      // The world wrote this tick again: it has not seen the answer (the repair of world_server.cpp).
      // Write the same answer again; a repeated answer changes nothing at the world.
      if (last_command) commands.write(*last_command);
      continue;
    }
    if (last_tick && sample->time() < last_time) {
      spdlog::info("{}: the world restarted (tick {} after {})", options.robot_id, sample->tick(), *last_tick);
    }
    last_tick = sample->tick();
    last_time = sample->time();
    const auto actions = controller.step(to_readings(*sample));
    last_command = to_command(options.robot_id, sample->tick(), actions);
    commands.write(*last_command);
    ++answered;
  }
  report(options, answered, filter);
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
