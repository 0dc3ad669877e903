// One agent per robot (docs/wire.md): a second `swarm_agent --id fb0` started by hand while the thesis
// experiment runs must lose to the agent already driving fb0, be told so through fb0's readings, and exit with
// kExitAnotherAgentOwnsRobot, while the run goes on undisturbed. A replacement for a killed agent, on the other
// hand, must take fb0 over rather than mistake the dead owner for a live one.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>

#include <cmath>
#include <condition_variable>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/topics.hpp"
#include "orchestrator/metrics.hpp"
#include "orchestrator/process.hpp"
#include "orchestrator/trajectory.hpp"
#include "robot_agent/node/agent_node.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

namespace msg = swarm_msgs::msg;

// A lockstep run goes as fast as the host and the agents allow (600 simulated s took 2.3 s on one machine), so the
// runs here have no end of their own: each test ends its run, as Ctrl-C would, once what it waits for happened
// and the swarm has run at least kTicks.
constexpr const char* kDuration = "1000000";
constexpr std::uint32_t kTicks = 6000;

// fb0's agent as the orchestrator starts it for experiments/thesis.argos.
std::vector<std::string> fb0_agent_argv(int domain) {
  return {bin("swarm_agent"), "--id", "fb0", "--controller", "spring_damper_line", "--domain", std::to_string(domain),
          "--seed", "124", "--tick-period", "0.1", "--param", "k=7", "--param", "c=1", "--param", "lambda=4",
          "--param", "d0=1"};
}

std::size_t count_lines_with(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

void expect_finite_line(const std::string& out, std::uint32_t ticks) {
  const orchestrator::Trajectories t = orchestrator::read_poses_csv(out + "/poses.csv");
  ASSERT_EQ(t.ticks.back(), ticks);
  std::vector<Eigen::Vector2d> line;
  for (const auto& [id, rows] : t.by_robot) {
    for (const auto& row : rows) {
      ASSERT_TRUE(std::isfinite(row.x) && std::isfinite(row.y) && std::isfinite(row.z) && std::isfinite(row.yaw))
          << id << " at tick " << row.tick;
    }
    if (rows.back().kind == "foot-bot") line.emplace_back(rows.back().x, rows.back().y);
  }
  ASSERT_EQ(line.size(), 4u);
  const orchestrator::LineMetrics lm = orchestrator::line_metrics(line, 1.0);
  EXPECT_LT(lm.rms_distance, 0.05);
  EXPECT_LT(lm.max_spacing_error, 0.10);
}

TEST(DuplicateAgent, SecondAgentForARobotIsToldAndExitsWhileTheFirstKeepsDriving) {
  const std::string out = fresh_dir("duplicate");
  const auto shm_before = shm_files();
  const int domain = test_domain(1);
  StatusProbe probe(domain);
  SwarmCli cli({"run", source("experiments/thesis.argos"), "--out", out, "--duration", kDuration, "--domain",
                std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(5, std::chrono::seconds(120))) << read_file(out + "/swarm.log");
  const pid_t original = agent_pid(cli.pid(), "fb0");
  ASSERT_GT(original, 0);
  std::vector<pid_t> started = children_named(cli.pid(), "swarm_agent");
  for (pid_t pid : children_named(cli.pid(), "swarm_world")) started.push_back(pid);
  ASSERT_EQ(started.size(), 9u);
  ASSERT_TRUE(probe.wait_for_owner("fb0", original, std::chrono::seconds(30)));

  orchestrator::ProcessGroup extra;
  const std::string log = out + "/duplicate_fb0.log";
  const std::size_t duplicate = extra.start("fb0-duplicate", fb0_agent_argv(domain), log);
  const pid_t duplicate_pid = extra.child(duplicate).pid;
  ASSERT_TRUE(extra.wait(duplicate, std::chrono::seconds(60))) << "the duplicate did not exit\n" << read_file(log);
  ASSERT_TRUE(cli.running()) << "the run ended before the duplicate was told";
  const orchestrator::ChildExit exit = *extra.child(duplicate).exit;
  EXPECT_FALSE(exit.signaled);
  EXPECT_EQ(exit.code, agent::kExitAnotherAgentOwnsRobot) << read_file(log);
  const std::string duplicate_log = read_file(log);
  EXPECT_EQ(count_lines_with(duplicate_log, "[error]"), 1u) << duplicate_log;
  EXPECT_NE(duplicate_log.find("[error] another agent owns fb0 (pid " + std::to_string(original) + "); exiting\n"),
            std::string::npos)
      << duplicate_log;

  // The original is still the owner, and still answering.
  const msg::RobotStatus during = probe.robot("fb0");
  EXPECT_EQ(during.owner().pid(), static_cast<std::uint32_t>(original));
  EXPECT_TRUE(process_exists(original));
  EXPECT_TRUE(probe.wait_for_tick(during.last_command_tick() + 20, std::chrono::seconds(60)));
  EXPECT_GT(probe.robot("fb0").last_command_tick(), during.last_command_tick());

  ASSERT_TRUE(probe.wait_for_tick(kTicks, std::chrono::seconds(300)));
  cli.signal(SIGINT);
  const CliResult result = cli.finish(std::chrono::seconds(60));
  ASSERT_EQ(result.exit_code, 130) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_FALSE(summary["completed"].get<bool>());
  const auto ticks = summary["ticks"].get<std::uint32_t>();
  EXPECT_GE(ticks, kTicks);
  EXPECT_EQ(summary["messages"]["missed_commands"], 0);
  const nlohmann::json& fb0 = robot_entry(summary, "fb0");
  ASSERT_TRUE(fb0.is_object()) << summary.dump(2);
  EXPECT_EQ(fb0["owner_pid"], original);
  EXPECT_TRUE(fb0["alive"].get<bool>());
  // One command per tick taken for fb0, the original's: the duplicate's answers to the same ticks were
  // rejected, not counted by the barrier a second time. (The run was stopped while it waited for a tick's
  // answers, which may all have come: that tick is not stepped.)
  EXPECT_GE(fb0["commands_received"].get<std::uint32_t>(), ticks);
  EXPECT_LE(fb0["commands_received"].get<std::uint32_t>(), ticks + 1);
  EXPECT_EQ(fb0["commands_missed"], 0);
  EXPECT_GE(fb0["commands_rejected_by"]["not_owner"].get<int>(), 1) << fb0;
  EXPECT_EQ(fb0["commands_rejected"], fb0["commands_rejected_by"]["not_owner"]) << fb0;
  bool reported = false;
  for (const auto& e : summary["faults"]["observed"]) {
    if (e["event"] == "second_writer_rejected" && e["robot"] == "fb0" && e["pid"] == duplicate_pid) reported = true;
    EXPECT_NE(e["event"], "owner_released") << e;
  }
  EXPECT_TRUE(reported) << summary["faults"].dump(2);
  expect_finite_line(out, ticks);

  for (pid_t pid : started) EXPECT_FALSE(process_exists(pid)) << pid;
  started.push_back(duplicate_pid);
  for (const auto& f : stale_shm(shm_before, started)) ADD_FAILURE() << "stale /dev/shm/" << f;
}

// Waits until the orchestrator has removed the data-sharing segments of the killed process `pid` (bytes 4-5 of a
// segment's GUID prefix are the low 16 bits of its owner's pid), on inotify events rather than by polling. A
// replacement started before that could have its brand-new shared-memory port taken for a stale one.
bool wait_for_shm_cleanup(pid_t pid, std::chrono::seconds timeout) {
  const int fd = ::inotify_init1(IN_CLOEXEC | IN_NONBLOCK);
  if (fd < 0) return false;
  ::inotify_add_watch(fd, "/dev/shm", IN_DELETE);
  auto left_behind = [pid] {
    const std::string prefix = "fast_datasharing_";
    for (const std::string& name : wire::list_fastdds_shm()) {
      if (name.rfind(prefix, 0) != 0 || name.size() < prefix.size() + 17) continue;
      const unsigned low = static_cast<unsigned>(std::stoul(name.substr(prefix.size() + 12, 2), nullptr, 16));
      const unsigned high = static_cast<unsigned>(std::stoul(name.substr(prefix.size() + 15, 2), nullptr, 16));
      if ((low | (high << 8)) == (static_cast<unsigned>(pid) & 0xffffu)) return true;
    }
    return false;
  };
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool clean = false;
  while (!(clean = !left_behind())) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) > 0) {
      char events[4096];
      while (::read(fd, events, sizeof events) > 0) {
      }
    }
  }
  ::close(fd);
  return clean;
}

// The owner is SIGKILLed. Its DDS writer stays matched (docs/wire.md), so fb0's readings keep naming it until
// the world finds it silent for the scenario's liveliness_timeout (8 s here, so that the replacement surely
// hears readings naming the dead owner). The replacement must not take the dead owner for a live one: it keeps
// answering, and takes fb0 over once the world frees it. The world frees fb0 after 8 wall seconds, while a
// lockstep run without fb0 goes as fast as the host allows (1200 simulated s took 4.5 s on one machine), so the
// run has no end of its own: once the replacement drives fb0, the test ends it as Ctrl-C would.
// On the default transport (UDPv4 only): before it, a SIGKILL that landed while the owner held a Fast DDS
// shared-memory lock it shared with the world could make the world abort (docs/robustness.md), and this test ran
// over UDP to stay about ownership.
TEST(DuplicateAgent, ReplacementWaitsOutTheKilledOwnerThenTakesTheRobotOver) {
  const std::string out = fresh_dir("takeover");
  const auto shm_before = shm_files();
  const int domain = test_domain(2);
  std::string scenario = read_file(source("experiments/thesis.argos"));
  const std::string from = "liveliness_timeout=\"1.0\"";
  ASSERT_NE(scenario.find(from), std::string::npos);
  scenario.replace(scenario.find(from), from.size(), "liveliness_timeout=\"8\"");
  const std::string scenario_path = out + "/thesis_slow_liveliness.argos";
  std::ofstream(scenario_path) << scenario;

  StatusProbe probe(domain);
  SwarmCli cli({"run", scenario_path, "--out", out + "/run", "--duration", kDuration, "--domain",
                std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(5, std::chrono::seconds(120))) << read_file(out + "/swarm.log");
  const pid_t original = agent_pid(cli.pid(), "fb0");
  ASSERT_GT(original, 0);
  std::vector<pid_t> started = children_named(cli.pid(), "swarm_agent");
  for (pid_t pid : children_named(cli.pid(), "swarm_world")) started.push_back(pid);
  ASSERT_TRUE(probe.wait_for_owner("fb0", original, std::chrono::seconds(30)));

  ASSERT_EQ(::kill(original, SIGKILL), 0);
  ASSERT_TRUE(wait_for_exit(original, std::chrono::seconds(10)));
  ASSERT_TRUE(wait_for_shm_cleanup(original, std::chrono::seconds(30)));
  orchestrator::ProcessGroup extra;
  const std::string log = out + "/replacement_fb0.log";
  const std::size_t replacement = extra.start("fb0-replacement", fb0_agent_argv(domain), log);
  const pid_t replacement_pid = extra.child(replacement).pid;
  ASSERT_TRUE(probe.wait_for_owner("fb0", replacement_pid, std::chrono::seconds(90))) << read_file(log);
  ASSERT_TRUE(cli.running()) << "the run ended before the replacement took over";
  // And it drives: the world takes its commands tick after tick.
  const msg::RobotStatus taken = probe.robot("fb0");
  EXPECT_TRUE(probe.wait_until(
      [&](std::uint32_t, const std::map<std::string, msg::RobotStatus>& robots) {
        return robots.at("fb0").last_command_tick() >= taken.last_command_tick() + 50;
      },
      std::chrono::seconds(60)))
      << read_file(log);
  // It heard readings naming the dead owner, and did not give up.
  EXPECT_NE(read_file(log).find("the world takes commands from agent pid " + std::to_string(original) +
                                "; answering until it is seen alive"),
            std::string::npos)
      << read_file(log);

  cli.signal(SIGINT);
  const CliResult result = cli.finish(std::chrono::seconds(60));
  ASSERT_EQ(result.exit_code, 130) << result.output;
  extra.poll();
  ASSERT_TRUE(extra.child(replacement).running()) << "the replacement exited\n" << read_file(log);
  extra.signal(replacement, SIGTERM);
  ASSERT_TRUE(extra.wait(replacement, std::chrono::seconds(30)));
  EXPECT_FALSE(extra.child(replacement).exit->signaled);
  EXPECT_EQ(extra.child(replacement).exit->code, 0) << read_file(log);
  EXPECT_EQ(read_file(log).find("[error]"), std::string::npos) << read_file(log);

  const auto summary = nlohmann::json::parse(read_file(out + "/run/summary.json"));
  EXPECT_FALSE(summary["completed"].get<bool>());
  const nlohmann::json& fb0 = robot_entry(summary, "fb0");
  EXPECT_EQ(fb0["owner_pid"], replacement_pid);
  EXPECT_TRUE(fb0["alive"].get<bool>());
  EXPECT_GE(fb0["commands_rejected_by"]["not_owner"].get<int>(), 1) << fb0;
  bool released = false, claimed = false;
  for (const auto& e : summary["faults"]["observed"]) {
    if (e["robot"] != "fb0") continue;
    if (e["event"] == "owner_released" && e["pid"] == original) released = true;
    if (e["event"] == "owner" && e["pid"] == replacement_pid) claimed = true;
  }
  EXPECT_TRUE(released) << summary["faults"].dump(2);
  EXPECT_TRUE(claimed) << summary["faults"].dump(2);
  const orchestrator::Trajectories t = orchestrator::read_poses_csv(out + "/run/poses.csv");
  for (const auto& row : t.by_robot.at("fb0")) {
    ASSERT_TRUE(std::isfinite(row.x) && std::isfinite(row.y) && std::isfinite(row.yaw)) << "tick " << row.tick;
  }

  for (pid_t pid : started) EXPECT_FALSE(process_exists(pid)) << pid;
  started.push_back(replacement_pid);
  for (const auto& f : stale_shm(shm_before, started)) ADD_FAILURE() << "stale /dev/shm/" << f;
}

}  // namespace
}  // namespace swarm::testing
