// The thesis scenario end to end as real processes over Fast DDS: 1 world + 8 agents + the orchestrator.
#include <gtest/gtest.h>
#include <signal.h>

#include <nlohmann/json.hpp>

#include "orchestrator/metrics.hpp"
#include "orchestrator/trajectory.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

TEST(ThesisRun, FootBotsFormALineAndEyeBotsOrbitOnACircle) {
  const std::string out = fresh_dir("thesis");
  const auto shm_before = shm_files();
  const int domain = test_domain(1);
  StatusProbe probe(domain);
  // 180 simulated s rather than the scenario's 60: its 600 lockstep ticks can be over in half a second, and the
  // probe has to match the world while it runs.
  SwarmCli cli({"run", source("experiments/thesis.argos"), "--out", out, "--duration", "180", "--domain",
                std::to_string(domain)},
               out + "/swarm.log");

  // While it runs: one world and eight agents, each its own process, children of the orchestrator.
  ASSERT_TRUE(probe.wait_for_tick(5, std::chrono::seconds(120))) << read_file(out + "/swarm.log");
  const auto worlds = children_named(cli.pid(), "swarm_world");
  const auto agents = children_named(cli.pid(), "swarm_agent");
  EXPECT_EQ(worlds.size(), 1u);
  EXPECT_EQ(agents.size(), 8u);
  EXPECT_EQ(probe.alive(), 8u);

  const CliResult result = cli.finish(std::chrono::seconds(300));
  ASSERT_EQ(result.exit_code, 0) << result.output;

  // Nothing left behind.
  for (pid_t pid : worlds) EXPECT_FALSE(process_exists(pid)) << pid;
  for (pid_t pid : agents) EXPECT_FALSE(process_exists(pid)) << pid;
  for (const auto& f : stale_shm(shm_before, concat(worlds, agents))) ADD_FAILURE() << "stale /dev/shm/" << f;

  // The formation, judged from the trajectories themselves.
  const orchestrator::Trajectories t = orchestrator::read_poses_csv(out + "/poses.csv");
  ASSERT_EQ(t.by_robot.size(), 8u);
  EXPECT_EQ(t.ticks.back(), 1800u);  // 180 s at 10 ticks/s
  std::vector<Eigen::Vector2d> line;
  std::vector<Eigen::Vector3d> circle, circle_before;
  for (const auto& [id, rows] : t.by_robot) {
    ASSERT_EQ(rows.size(), t.ticks.size()) << id;
    EXPECT_TRUE(rows.back().alive) << id;
    if (rows.back().kind == "foot-bot") line.emplace_back(rows.back().x, rows.back().y);
    if (rows.back().kind == "eye-bot") {
      circle.emplace_back(rows.back().x, rows.back().y, rows.back().z);
      const auto& earlier = rows[rows.size() - 11];  // 1 s before the end
      circle_before.emplace_back(earlier.x, earlier.y, earlier.z);
    }
  }
  ASSERT_EQ(line.size(), 4u);
  ASSERT_EQ(circle.size(), 4u);
  const orchestrator::LineMetrics lm = orchestrator::line_metrics(line, 1.0);
  EXPECT_LT(lm.rms_distance, 0.05);
  EXPECT_LT(lm.max_spacing_error, 0.10);
  const orchestrator::CircleMetrics cm = orchestrator::circle_metrics(circle, {0, 0}, 3.0);
  EXPECT_LT(cm.max_altitude_error, 0.1);
  EXPECT_LT(cm.radius_spread, 0.05);
  EXPECT_LT(cm.max_gap_error * 180 / M_PI, 10.0);
  const double omega = orchestrator::mean_angular_speed(circle_before, circle, {0, 0}, 1.0);
  EXPECT_GT(std::abs(omega), 0.05) << "eye-bots stopped orbiting";

  // summary.json carries the same judgement, and the run's facts.
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_EQ(summary["mode"], "lockstep");
  EXPECT_EQ(summary["seed"], 124);
  EXPECT_EQ(summary["ticks"], 1800);
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_GT(summary["real_time_factor"].get<double>(), 1.0);
  EXPECT_EQ(summary["robots"].size(), 8u);
  EXPECT_NEAR(summary["formation"]["sdl"]["rms_distance_to_line"].get<double>(), lm.rms_distance, 1e-5);
  EXPECT_NEAR(summary["formation"]["ebc"]["radius_spread"].get<double>(), cm.radius_spread, 1e-5);
  EXPECT_EQ(summary["messages"]["missed_commands"], 0);
}

// Realtime with <time reading_spread="0.5">: robot i of 8 gets its readings i/8 of the way through half of
// what is left of the tick after the step, so the agents run one after the other instead of all at once, and
// the swarm still forms. Without the attribute every reading leaves at the tick's start.
TEST(ThesisRun, RealtimeReadingsSpreadOverTheTickAndTheSwarmStillForms) {
  const std::string out = fresh_dir("spread");
  std::string text = read_file(source("experiments/thesis.argos"));
  const std::string anchor = R"(<time mode="lockstep")";
  const auto at = text.find(anchor);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, anchor.size(), R"(<time mode="realtime" reading_spread="0.5")");
  const std::string scenario = out + "/thesis_spread.argos";
  std::ofstream(scenario) << text;
  const CliResult result = run_swarm({"run", scenario, "--out", out, "--duration", "30", "--domain",
                                      std::to_string(test_domain(6)), "--quiet"},
                                     out + "/swarm.log");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_EQ(summary["mode"], "realtime");
  const auto& timing = summary["timing"];
  EXPECT_EQ(timing["reading_spread"].get<double>(), 0.5);
  // 8 readings a tick, the last 7/8 x 0.5 x (100 ms - the step) in: at least 30 ms, and never past the half.
  const auto& offset = timing["reading_offset_ms"];
  EXPECT_EQ(offset["count"].get<int>(), 300 * 8);
  EXPECT_GT(offset["max"].get<double>(), 30.0);
  EXPECT_LT(offset["p50"].get<double>(), 50.0);
  EXPECT_GT(offset["p50"].get<double>(), 10.0);
  // The formation (realtime: a command or two may be late on a loaded machine, so the bands are the issue's).
  EXPECT_LT(summary["formation"]["sdl"]["rms_distance_to_line"].get<double>(), 0.05);
  EXPECT_LT(summary["formation"]["sdl"]["max_spacing_error"].get<double>(), 0.10);
  EXPECT_LT(summary["formation"]["ebc"]["radius_spread"].get<double>(), 0.05);
  EXPECT_LT(summary["formation"]["ebc"]["max_angular_gap_error_deg"].get<double>(), 10.0);
}

// With a discovery server (the default above 16 robots), every process, the server included, closes its
// participant: the orchestrator finds nothing in /dev/shm to clean up. The server is stopped last and with the
// signal it shuts down cleanly on; killed with SIGTERM first, it used to leave its segments and every client's
// port behind (two files per participant).
TEST(ThesisRun, WithADiscoveryServerEveryProcessLeavesCleanly) {
  const std::string out = fresh_dir("discovery_server");
  const auto shm_before = shm_files();
  const CliResult result = run_swarm({"run", source("experiments/thesis.argos"), "--out", out, "--duration", "3",
                                      "--discovery", "server", "--domain", std::to_string(test_domain(7)), "--quiet"},
                                     out + "/swarm.log");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_EQ(summary["discovery"], "server");
  EXPECT_EQ(summary["ticks"], 30);
  EXPECT_EQ(summary["stale_shm_removed"], 0) << read_file(out + "/swarm.log");
  const auto processes = expect_clean_exits(summary);
  EXPECT_EQ(processes.count("discovery"), 1u);
  for (const auto& f : stale_shm(shm_before, pids_of(processes))) ADD_FAILURE() << "stale /dev/shm/" << f;
}

TEST(ThesisRun, LockstepRerunsAreByteIdenticalAndTheSeedMatters) {
  const std::string a = fresh_dir("det_a"), b = fresh_dir("det_b"), c = fresh_dir("det_c");
  const std::string scenario = source("experiments/thesis.argos");
  for (const auto& [dir, seed] : {std::pair{a, "7"}, std::pair{b, "7"}, std::pair{c, "8"}}) {
    const CliResult r = run_swarm({"run", scenario, "--out", dir, "--duration", "20", "--seed", seed, "--quiet",
                                   "--domain", std::to_string(test_domain(2))},
                                  dir + "/swarm.log");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const std::string poses_a = read_file(a + "/poses.csv");
  ASSERT_GT(poses_a.size(), 1000u);
  EXPECT_EQ(poses_a.rfind("time,tick,robot,kind,x,y,z,yaw,alive\n", 0), 0u);
  EXPECT_EQ(poses_a, read_file(b + "/poses.csv"));
  EXPECT_NE(poses_a, read_file(c + "/poses.csv"));
  // The LEDs too (the line controller colours them by its spacing error, the eye-bots by their phase).
  const std::string leds_a = read_file(a + "/leds.csv");
  EXPECT_EQ(leds_a.rfind("time,tick,robot,led,r,g,b\n", 0), 0u);
  EXPECT_NE(leds_a.find(",fb0,0,"), std::string::npos) << leds_a.substr(0, 500);
  EXPECT_EQ(leds_a, read_file(b + "/leds.csv"));
}

TEST(ThesisRun, CtrlCStopsEverythingAndLeavesNothingBehind) {
  const std::string out = fresh_dir("sigint");
  const auto shm_before = shm_files();
  const int domain = test_domain(3);
  StatusProbe probe(domain);
  SwarmCli cli({"run", source("experiments/thesis.argos"), "--out", out, "--duration", "100000", "--domain",
                std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(20, std::chrono::seconds(120))) << read_file(out + "/swarm.log");
  const auto agents = children_named(cli.pid(), "swarm_agent");
  const auto worlds = children_named(cli.pid(), "swarm_world");
  ASSERT_EQ(agents.size(), 8u);
  cli.signal(SIGINT);
  const CliResult result = cli.finish(std::chrono::seconds(60));
  EXPECT_EQ(result.exit_code, 130) << result.output;
  for (pid_t pid : agents) EXPECT_FALSE(process_exists(pid)) << pid;
  for (pid_t pid : worlds) EXPECT_FALSE(process_exists(pid)) << pid;
  for (const auto& f : stale_shm(shm_before, concat(worlds, agents))) ADD_FAILURE() << "stale /dev/shm/" << f;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_FALSE(summary["completed"].get<bool>());
  EXPECT_GT(summary["ticks"].get<int>(), 20);
}

TEST(ThesisRun, KilledOrchestratorTakesItsChildrenAlong) {
  const std::string out = fresh_dir("sigkill");
  const auto shm_before = shm_files();
  const int domain = test_domain(4);
  StatusProbe probe(domain);
  SwarmCli cli({"run", source("experiments/thesis.argos"), "--out", out, "--duration", "100000", "--domain",
                std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(5, std::chrono::seconds(120))) << read_file(out + "/swarm.log");
  const auto agents = children_named(cli.pid(), "swarm_agent");
  const auto worlds = children_named(cli.pid(), "swarm_world");
  ASSERT_EQ(agents.size(), 8u);
  cli.signal(SIGKILL);
  const CliResult result = cli.finish(std::chrono::seconds(30));
  EXPECT_TRUE(result.signaled);
  // PR_SET_PDEATHSIG sends each child SIGTERM; they close their participants and exit. They are no longer
  // anyone's children we can wait for, so wait on their pidfds.
  for (pid_t pid : agents) EXPECT_TRUE(wait_for_exit(pid, std::chrono::seconds(20))) << pid;
  for (pid_t pid : worlds) EXPECT_TRUE(wait_for_exit(pid, std::chrono::seconds(20))) << pid;
  for (const auto& f : stale_shm(shm_before, concat(worlds, agents))) ADD_FAILURE() << "stale /dev/shm/" << f;
}

}  // namespace
}  // namespace swarm::testing
