// No agent can bring the world down, and no world an agent (docs/robustness.md): on the DEFAULT transport, no
// process of a run maps any shared memory, so none can hold a lock another waits on. Agents are frozen for longer
// than Fast DDS's 1 s interprocess lock timeout, again and again, and killed while a lockstep world runs at full
// speed (hundreds of command writes a second each); the world is frozen for longer than the agents' world timeout.
// Nothing but the robot concerned is affected, and everything comes back. Before UDPv4 became the default, a
// 1.5 s stop ended the world within 5 to 192 stop/continue cycles, and each of these runs mapped
// fast_datasharing_* segments in every process.
#include <gtest/gtest.h>
#include <signal.h>

#include <swarm_msgs/swarm_msgsPubSubTypes.h>

#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/topics.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

using std::chrono::seconds;
namespace dds = eprosima::fastdds::dds;

// The /dev/shm files process `pid` has mapped (its memory map names them).
std::vector<std::string> shm_mappings(pid_t pid) {
  std::vector<std::string> out;
  std::ifstream maps("/proc/" + std::to_string(pid) + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto at = line.find("/dev/shm/");
    if (at != std::string::npos) out.push_back(line.substr(at));
  }
  return out;
}

void expect_no_shared_memory(const std::vector<pid_t>& pids) {
  for (pid_t pid : pids) {
    const auto mapped = shm_mappings(pid);
    EXPECT_TRUE(mapped.empty()) << "pid " << pid << " maps " << mapped.size() << " files, e.g. " << mapped.front();
  }
}

bool robot_alive_is(StatusProbe& probe, const std::string& robot, bool alive, seconds timeout) {
  return probe.wait_until(
      [&](std::uint32_t, const std::map<std::string, msg::RobotStatus>& robots) {
        auto it = robots.find(robot);
        return it != robots.end() && it->second.alive() == alive;
      },
      timeout);
}

std::vector<std::string> thesis_robots() { return {"fb0", "fb1", "fb2", "fb3", "eb0", "eb1", "eb2", "eb3"}; }

int count_of(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (auto at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

// The eight agents' logs all hold `text` at least `times` times (the agents write them as they go; polled, as no
// event says so).
bool every_log_holds(const std::string& out, const std::string& text, int times, seconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    bool all = true;
    for (const auto& robot : thesis_robots()) {
      if (count_of(read_file(out + "/logs/" + robot + ".log"), text) < times) all = false;
    }
    if (all) return true;
    if (std::chrono::steady_clock::now() >= give_up) return false;
    ::poll(nullptr, 0, 50);
  }
}

TEST(AgentSurvival, LongFreezesAndKillsMidBurstCostOnlyTheirRobotOnTheDefaultTransport) {
  const std::string out = fresh_dir("agent_survival");
  const auto shm_before = shm_files();
  const int domain = test_domain(51);
  StatusProbe probe(domain);
  // Lockstep, as long as it takes: the world runs as fast as its agents answer, so a kill lands among bursts of
  // command writes, and a frozen agent is the one the barrier waits for until it is marked dead.
  SwarmCli cli({"run", source("experiments/thesis.argos"), "--out", out, "--duration", "100000", "--domain",
                std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(20, seconds(120))) << read_file(out + "/swarm.log");
  const auto worlds = children_named(cli.pid(), "swarm_world");
  ASSERT_EQ(worlds.size(), 1u);
  const pid_t world = worlds.front();
  expect_no_shared_memory(concat(worlds, children_named(cli.pid(), "swarm_agent")));

  // Every agent in turn, twice: frozen until the world has marked it dead (1 s of silence, the scenario's
  // liveliness_timeout) and has stepped 20 more ticks without it, then continued until it is alive again.
  int freezes = 0;
  for (int round = 0; round < 2; ++round) {
    for (const auto& robot : thesis_robots()) {
      const pid_t agent = agent_pid(cli.pid(), robot);
      ASSERT_GT(agent, 0) << robot;
      ASSERT_EQ(::kill(agent, SIGSTOP), 0);
      ASSERT_TRUE(robot_alive_is(probe, robot, false, seconds(30))) << robot << " frozen but not marked dead";
      ASSERT_TRUE(probe.wait_for_tick(probe.tick() + 20, seconds(30))) << "the world stopped with " << robot << " frozen";
      ASSERT_EQ(::kill(agent, SIGCONT), 0);
      ASSERT_TRUE(robot_alive_is(probe, robot, true, seconds(30))) << robot << " did not come back";
      ASSERT_TRUE(process_exists(world));
      ++freezes;
    }
  }
  EXPECT_EQ(freezes, 16);

  // SIGKILL while the lockstep world runs at full speed, then `swarm restart`: the new agent takes its robot back.
  for (const std::string robot : {"fb1", "eb2", "fb3", "eb0"}) {
    const pid_t agent = agent_pid(cli.pid(), robot);
    ASSERT_GT(agent, 0) << robot;
    const std::uint32_t before = probe.tick();
    ASSERT_TRUE(probe.wait_for_tick(before + 5, seconds(30)));  // mid-run, commands flowing
    ASSERT_EQ(::kill(agent, SIGKILL), 0);
    ASSERT_TRUE(robot_alive_is(probe, robot, false, seconds(30))) << robot << " killed but not marked dead";
    const CliResult restart = run_swarm({"restart", robot, "--run", std::to_string(cli.pid())},
                                        out + "/restart_" + robot + ".log", seconds(30));
    ASSERT_EQ(restart.exit_code, 0) << restart.output;
    ASSERT_TRUE(robot_alive_is(probe, robot, true, seconds(60))) << robot << " restarted but not alive";
    ASSERT_TRUE(process_exists(world));
  }
  ASSERT_TRUE(probe.wait_for_tick(probe.tick() + 20, seconds(30)));

  cli.signal(SIGINT);
  const CliResult result = cli.finish(seconds(60));
  EXPECT_EQ(result.exit_code, 130) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_EQ(summary["transport"], "udp");
  for (const auto& process : summary["processes"]) {
    // The killed agents were SIGKILLed by the test; the world, interrupted, exits 130 with its results written;
    // every other process stopped cleanly.
    if (process["name"] == "world") {
      EXPECT_EQ(process["exit"], "code 130");
    } else if (process["exit"] != "signal 9") {
      EXPECT_EQ(process["exit"], "code 0") << process.dump();
    }
    EXPECT_FALSE(process_exists(process["pid"].get<pid_t>())) << process.dump();
  }
  int killed = 0;
  for (const auto& exit : summary["faults"]["agent_exits"]) {
    if (exit["exit"] == "signal 9") ++killed;
  }
  EXPECT_GE(killed, 4) << summary["faults"]["agent_exits"].dump();
  EXPECT_EQ(count_of(read_file(out + "/logs/world.log"), "Interprocess"), 0);
  for (const auto& f : stale_shm(shm_before, process_pids(read_file(out + "/summary.json")))) {
    ADD_FAILURE() << "stale /dev/shm/" << f;
  }
}

TEST(AgentSurvival, AFrozenWorldAbortsNoAgentAndTheRunGoesOnWhenItContinues) {
  const std::string out = fresh_dir("world_frozen");
  const auto shm_before = shm_files();
  const int domain = test_domain(53);
  StatusProbe probe(domain);
  SwarmCli cli({"run", source("experiments/thesis.argos"), "--out", out, "--mode", "realtime", "--duration", "20",
                "--domain", std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(10, seconds(120))) << read_file(out + "/swarm.log");
  const auto worlds = children_named(cli.pid(), "swarm_world");
  ASSERT_EQ(worlds.size(), 1u);
  const auto agents = children_named(cli.pid(), "swarm_agent");
  ASSERT_EQ(agents.size(), 8u);
  expect_no_shared_memory(concat(worlds, agents));

  // Frozen until every agent has noticed (2 s without readings, their --world-timeout), twice.
  for (int round = 1; round <= 2; ++round) {
    ASSERT_EQ(::kill(worlds.front(), SIGSTOP), 0);
    const bool noticed = every_log_holds(out, "waiting for the world to come back", round, seconds(30));
    ASSERT_EQ(::kill(worlds.front(), SIGCONT), 0);
    ASSERT_TRUE(noticed) << "round " << round << ": not every agent reported the world lost";
    for (pid_t agent : agents) ASSERT_TRUE(process_exists(agent)) << "agent " << agent << " died with the world frozen";
    ASSERT_TRUE(every_log_holds(out, "readings again", round, seconds(30))) << "round " << round;
    ASSERT_TRUE(probe.wait_for_tick(probe.tick() + 10, seconds(30))) << "round " << round;
  }

  const CliResult result = cli.finish(seconds(120));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_TRUE(summary["faults"]["agent_exits"].empty()) << summary["faults"]["agent_exits"].dump();
  const auto processes = expect_clean_exits(summary);  // every agent exited 0 on the orchestrator's SIGTERM
  EXPECT_EQ(processes.size(), 9u);
  for (const auto& robot : summary["robots"]) EXPECT_TRUE(robot["alive"].get<bool>()) << robot["id"];
  for (const auto& f : stale_shm(shm_before, pids_of(processes))) ADD_FAILURE() << "stale /dev/shm/" << f;
}

// A hostile agent that floods its robot's command topic (valid commands, as fast as one thread can write them,
// after the real agent of fb1 is killed, so the flood owns fb1) and one that joins fb2's readings and never
// reads them (after fb2's agent is killed): the world keeps stepping in real time, the other six robots stay
// alive and answered, and the run completes.
TEST(AgentSurvival, AFloodingAndANeverReadingAgentCostOnlyTheirOwnRobot) {
  const std::string out = fresh_dir("hostile_agents");
  const auto shm_before = shm_files();
  const int domain = test_domain(57);
  StatusProbe probe(domain);
  SwarmCli cli({"run", source("experiments/thesis.argos"), "--out", out, "--mode", "realtime", "--duration", "16",
                "--domain", std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(10, seconds(120))) << read_file(out + "/swarm.log");
  for (const std::string robot : {"fb1", "fb2"}) {
    const pid_t agent = agent_pid(cli.pid(), robot);
    ASSERT_GT(agent, 0);
    ASSERT_EQ(::kill(agent, SIGKILL), 0);
    ASSERT_TRUE(robot_alive_is(probe, robot, false, seconds(30))) << robot;
  }

  wire::Participant hostile(wire::ParticipantOptions{domain, "test_hostile_agents"});
  wire::Writer<msg::FootBotCommand, msg::FootBotCommandPubSubType> flood(hostile, wire::command_topic("fb1"),
                                                                         wire::command_writer_qos());
  // A reader whose listener never takes a sample: its history (keep last 1) stays full.
  dds::DataReader* deaf = hostile.create_reader(hostile.topic<msg::FootBotSensorsPubSubType>(wire::sensors_topic("fb2")),
                                                wire::sensors_reader_qos(), nullptr);
  std::atomic<bool> flooding{true};
  std::atomic<std::uint64_t> written{0};
  std::thread flooder([&] {
    msg::FootBotCommand c;
    c.robot("fb1");
    c.agent_pid(static_cast<std::uint32_t>(::getpid()));
    c.left_wheel_speed(1.0);
    c.right_wheel_speed(1.0);
    while (flooding) {
      c.tick(probe.tick());
      if (flood.write(c)) ++written;
    }
  });
  const std::uint32_t flood_from = probe.tick();
  // 4 s of simulated time under the flood: the realtime world still gets there, within a generous wall bound.
  const bool stepped = probe.wait_for_tick(flood_from + 40, seconds(20));
  const std::uint32_t alive_during = probe.alive();
  flooding = false;
  flooder.join();
  hostile.delete_reader(deaf);
  ASSERT_TRUE(stepped) << "the world did not step 40 ticks under the flood";
  EXPECT_GT(written.load(), 1000u);
  EXPECT_GE(alive_during, 6u) << "a robot other than fb1 and fb2 died under the flood";

  const CliResult result = cli.finish(seconds(120));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  for (const auto& robot : summary["robots"]) {
    if (robot["id"] == "fb1" || robot["id"] == "fb2") continue;
    EXPECT_TRUE(robot["alive"].get<bool>()) << robot["id"];
  }
  // The flood reached the world and was judged, sample by sample: the first command of each tick applied as fb1's,
  // the rest counted as repeats of a tick already answered.
  const auto& fb1 = robot_entry(summary, "fb1");
  EXPECT_GT(fb1["commands_received"].get<std::uint64_t>(), 10u) << fb1.dump();
  EXPECT_GT(fb1["commands_repeated"].get<std::uint64_t>(), 1000u) << fb1.dump();
  for (const auto& f : stale_shm(shm_before, process_pids(read_file(out + "/summary.json")))) {
    ADD_FAILURE() << "stale /dev/shm/" << f;
  }
}

}  // namespace
}  // namespace swarm::testing
