// Hostile traffic: while the thesis experiment runs, a rogue DDS participant joins its domain and publishes
// bad commands on rt/fb0/cmd and rt/eb0/cmd. A second writer on a topic is legal DDS, so nothing stops it from
// matching; the world must judge every sample: reject and count what is bad or not from the robot's owner,
// keep stepping, and keep applying the real agent's commands.
//
// "Oversized" commands cannot be sent by a conforming writer: the types are @final and bounded (fixed arrays,
// string<16>), and the generated types truncate a longer robot string to 16 characters before it is
// serialised. The longest robot field that can be expressed, 16 characters that name no robot, is sent below.
#include <gtest/gtest.h>
#include <signal.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/topics.hpp"
#include "orchestrator/metrics.hpp"
#include "orchestrator/trajectory.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

namespace msg = swarm_msgs::msg;
namespace dds = eprosima::fastdds::dds;

// The run is open-ended for the test's purpose (a quiet machine steps the thesis at several hundred ticks per
// second, a busy one at tens): it is stopped with Ctrl-C once the attack is judged and the line has had the
// scenario's own 60 s of simulated time (kMinTicks) to form.
constexpr const char* kDuration = "100000";
constexpr std::uint32_t kMinTicks = 600;
constexpr int kRounds = 12;  // rounds of hostile commands, one per world status

// A command writer of the rogue, with an event for "matched the world's reader".
template <class Msg, class PubSubType>
class RogueWriter : private dds::DataWriterListener {
 public:
  RogueWriter(wire::Participant& participant, const std::string& topic) : participant_(participant) {
    dds::DataWriterQos qos = wire::command_writer_qos();
    // A rogue picks whatever QoS it likes. This one keeps all it writes, so that every hostile sample reaches
    // the world and is counted; and it uses no data-sharing, so that the test owns no /dev/shm segment.
    qos.history().depth = 64;
    qos.resource_limits().max_samples = 64;
    qos.resource_limits().max_samples_per_instance = 64;
    qos.data_sharing().off();
    writer_ = participant.create_writer(participant.topic<PubSubType>(topic), qos, this);
  }
  ~RogueWriter() override { participant_.delete_writer(writer_); }

  bool wait_matched(std::chrono::seconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return matched_changed_.wait_for(lock, timeout, [this] { return matched_ > 0; });
  }
  void write(Msg msg) { ASSERT_TRUE(writer_->write(&msg)); }

 private:
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& status) override {
    std::lock_guard<std::mutex> lock(mutex_);
    matched_ = status.current_count;
    matched_changed_.notify_all();
  }

  wire::Participant& participant_;
  dds::DataWriter* writer_ = nullptr;
  std::mutex mutex_;
  std::condition_variable matched_changed_;
  int matched_ = 0;
};

msg::FootBotCommand foot_bot_command(const std::string& robot, std::uint32_t tick, double left, double right) {
  msg::FootBotCommand c;
  c.robot(robot);
  c.tick(tick);
  c.left_wheel_speed(left);
  c.right_wheel_speed(right);
  c.agent_pid(static_cast<std::uint32_t>(::getpid()));
  return c;
}

TEST(RoguePublisher, WorldRejectsCountsAndKeepsSteppingWhileTheRealAgentDrives) {
  const std::string out = fresh_dir("rogue");
  const auto shm_before = shm_files();
  const int domain = test_domain(0);
  // The thesis scenario with a 10 s tick deadline and liveliness timeout: this test is about judging hostile
  // samples, and asserts that the real agents answered every tick; a starved machine (CI neighbours, parallel
  // builds) must not turn a slow tick into a missed one here. Deadlines are test_faults' subject.
  std::string text = read_file(source("experiments/thesis.argos"));
  const std::string timing = R"(tick_deadline="1.0" liveliness_timeout="1.0")";
  const std::size_t at = text.find(timing);
  ASSERT_NE(at, std::string::npos) << "experiments/thesis.argos changed its <time> element";
  text.replace(at, timing.size(), R"(tick_deadline="10.0" liveliness_timeout="10.0")");
  const std::string scenario = out + "/thesis_patient.argos";
  std::ofstream(scenario) << text;
  StatusProbe probe(domain);
  SwarmCli cli({"run", scenario, "--out", out, "--duration", kDuration, "--domain",
                std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(5, std::chrono::seconds(120))) << read_file(out + "/swarm.log");
  const pid_t fb0_agent = agent_pid(cli.pid(), "fb0");
  ASSERT_GT(fb0_agent, 0);
  std::vector<pid_t> started = children_named(cli.pid(), "swarm_agent");
  for (pid_t pid : children_named(cli.pid(), "swarm_world")) started.push_back(pid);
  ASSERT_EQ(started.size(), 9u);

  std::uint32_t attack_end_tick = 0;
  {
    wire::Participant rogue(wire::ParticipantOptions{domain, "rogue", true});
    RogueWriter<msg::FootBotCommand, msg::FootBotCommandPubSubType> fb0(rogue, wire::command_topic("fb0"));
    RogueWriter<msg::EyeBotCommand, msg::EyeBotCommandPubSubType> eb0(rogue, wire::command_topic("eb0"));
    ASSERT_TRUE(fb0.wait_matched(std::chrono::seconds(60)));
    ASSERT_TRUE(eb0.wait_matched(std::chrono::seconds(60)));
    ASSERT_TRUE(cli.running()) << "the run ended before the rogue matched; raise kDuration";

    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (int round = 0; round < kRounds; ++round) {
      ASSERT_TRUE(probe.next(std::chrono::seconds(30))) << "no world status";
      const std::uint32_t now = probe.tick();
      fb0.write(foot_bot_command("fb0", now, nan, 1.0));                // non-finite
      fb0.write(foot_bot_command("fb0", now, 1.0, -inf));               // non-finite
      fb0.write(foot_bot_command("fb1", now, 5.0, -5.0));               // another robot's id
      fb0.write(foot_bot_command("fb0_padded_to_16", now, 5.0, -5.0));  // 16 characters, names no robot
      fb0.write(foot_bot_command("fb0", now + 1000000, 5.0, -5.0));     // far in the future
      fb0.write(foot_bot_command("fb0", std::numeric_limits<std::uint32_t>::max(), 5.0, -5.0));
      fb0.write(foot_bot_command("fb0", now, 10.0, -10.0));  // well-formed, but the rogue does not own fb0
      msg::EyeBotCommand eye;
      eye.robot("eb0");
      eye.tick(now);
      eye.mode(7);  // no such FLIGHT_MODE_*
      eye.z(3.0);
      eb0.write(eye);
    }
    // Every hostile sample is counted (the rogue's history keeps them all until acknowledged).
    const std::uint32_t expected = 7 * kRounds;
    ASSERT_TRUE(probe.wait_until(
        [&](std::uint32_t, const auto& robots) {
          auto fb = robots.find("fb0");
          auto eb = robots.find("eb0");
          return fb != robots.end() && fb->second.commands_rejected() >= expected && eb != robots.end() &&
                 eb->second.commands_rejected() >= static_cast<std::uint32_t>(kRounds);
        },
        std::chrono::seconds(60)))
        << "the world did not count the rogue's commands";
    attack_end_tick = probe.tick();
    // The real agent still owns fb0 and answers.
    ASSERT_TRUE(probe.wait_until(
        [&](std::uint32_t, const auto& robots) {
          auto fb = robots.find("fb0");
          return fb != robots.end() && fb->second.owner().pid() == static_cast<std::uint32_t>(fb0_agent) &&
                 fb->second.alive() && fb->second.last_command_tick() > attack_end_tick;
        },
        std::chrono::seconds(60)));
  }
  // The world keeps stepping after the attack, to the end.
  EXPECT_TRUE(probe.wait_for_tick(std::max(attack_end_tick + 20, kMinTicks), std::chrono::seconds(300)));
  cli.signal(SIGINT);
  const CliResult result = cli.finish(std::chrono::seconds(120));
  ASSERT_EQ(result.exit_code, 130) << result.output;  // interrupted, as asked

  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  const std::uint32_t ticks = summary["ticks"].get<std::uint32_t>();
  EXPECT_GE(ticks, kMinTicks);
  EXPECT_EQ(summary["messages"]["missed_commands"], 0);
  const nlohmann::json& fb0 = robot_entry(summary, "fb0");
  ASSERT_TRUE(fb0.is_object()) << summary.dump(2);
  EXPECT_GE(fb0["commands_rejected"].get<int>(), 7 * kRounds);
  const nlohmann::json& why = fb0["commands_rejected_by"];
  EXPECT_GE(why["non_finite"].get<int>(), 2 * kRounds) << why;
  EXPECT_GE(why["wrong_robot"].get<int>(), 2 * kRounds) << why;
  EXPECT_GE(why["future_tick"].get<int>(), 2 * kRounds) << why;
  EXPECT_GE(why["not_owner"].get<int>(), kRounds) << why;
  // The barrier took exactly one command per tick for fb0, the real agent's: the rogue's well-formed commands
  // for the current tick neither answered it nor counted twice.
  // (At the stop the world may hold the answer to readings it had published and not yet stepped: ticks + 1.)
  EXPECT_GE(fb0["commands_received"].get<std::uint32_t>(), ticks);
  EXPECT_LE(fb0["commands_received"].get<std::uint32_t>(), ticks + 1);
  EXPECT_EQ(fb0["commands_missed"], 0);
  EXPECT_EQ(fb0["owner_pid"], fb0_agent);
  EXPECT_TRUE(fb0["alive"].get<bool>());
  const nlohmann::json& eb0 = robot_entry(summary, "eb0");
  EXPECT_GE(eb0["commands_rejected_by"]["bad_mode"].get<int>(), kRounds) << eb0;
  EXPECT_GE(eb0["commands_received"].get<std::uint32_t>(), ticks);
  EXPECT_LE(eb0["commands_received"].get<std::uint32_t>(), ticks + 1);
  for (const char* other : {"fb1", "fb2", "fb3", "eb1", "eb2", "eb3"}) {
    EXPECT_EQ(robot_entry(summary, other)["commands_rejected"], 0) << other;
  }

  // fb0 was never driven by the rogue: finite poses throughout, and the line still forms.
  const orchestrator::Trajectories t = orchestrator::read_poses_csv(out + "/poses.csv");
  ASSERT_EQ(t.ticks.back(), ticks);
  for (const auto& row : t.by_robot.at("fb0")) {
    ASSERT_TRUE(std::isfinite(row.x) && std::isfinite(row.y) && std::isfinite(row.yaw)) << "tick " << row.tick;
  }
  std::vector<Eigen::Vector2d> line;
  for (const auto& [id, rows] : t.by_robot) {
    if (rows.back().kind == "foot-bot") line.emplace_back(rows.back().x, rows.back().y);
  }
  ASSERT_EQ(line.size(), 4u);
  const orchestrator::LineMetrics lm = orchestrator::line_metrics(line, 1.0);
  EXPECT_LT(lm.rms_distance, 0.05);
  EXPECT_LT(lm.max_spacing_error, 0.10);

  for (pid_t pid : started) EXPECT_FALSE(process_exists(pid)) << pid;
  for (const auto& f : stale_shm(shm_before, started)) ADD_FAILURE() << "stale /dev/shm/" << f;
}

}  // namespace
}  // namespace swarm::testing
