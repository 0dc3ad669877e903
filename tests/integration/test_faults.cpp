// Faults while the swarm runs, with real processes: a scheduled kill and restart of a foot-bot's agent, and
// a plain `kill -9` of an eye-bot's agent from outside, in realtime mode. The world must mark each dead within
// about a second, stop its robot, keep the others in formation, and take a restarted agent back.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "orchestrator/metrics.hpp"
#include "orchestrator/trajectory.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

std::string thesis_with_faults(const std::string& dir) {
  std::string text = read_file(source("experiments/thesis.argos"));
  const std::string anchor = "</cosimulation>";
  const auto at = text.find(anchor);
  if (at == std::string::npos) throw std::runtime_error("thesis.argos has no <cosimulation>");
  text.insert(at, R"(<faults>
      <fault time="20" action="kill" robot="fb3"/>
      <fault time="30" action="restart" robot="fb3"/>
    </faults>
  )");
  const std::string path = dir + "/thesis_faults.argos";
  std::ofstream(path) << text;
  return path;
}

const orchestrator::PoseRow& row_at(const orchestrator::Trajectories& t, const std::string& robot, double time) {
  const auto& rows = t.by_robot.at(robot);
  for (const auto& r : rows) {
    if (r.time >= time - 1e-9) return r;
  }
  return rows.back();
}

TEST(Faults, KilledAgentsAreMarkedDeadTheSwarmHoldsAndARestartedAgentRejoins) {
  const std::string out = fresh_dir("faults");
  const auto shm_before = shm_files();
  const int domain = test_domain(5);
  StatusProbe probe(domain);
  SwarmCli cli({"run", thesis_with_faults(out), "--out", out, "--duration", "42", "--mode", "realtime", "--domain",
                std::to_string(domain), "--quiet"},
               out + "/swarm.log");

  // At t = 10 s someone outside kills eb2's agent with SIGKILL.
  ASSERT_TRUE(probe.wait_for_tick(100, std::chrono::seconds(120))) << read_file(out + "/swarm.log");
  const CliResult status = run_swarm({"status", "--json", "--run", std::to_string(cli.pid())}, out + "/status.log",
                                     std::chrono::seconds(30));
  ASSERT_EQ(status.exit_code, 0) << status.output;
  const auto robots = nlohmann::json::parse(status.output)["robots"];
  pid_t eb2 = -1;
  for (const auto& r : robots) {
    if (r["robot"] == "eb2") eb2 = r["pid"].get<pid_t>();
  }
  ASSERT_GT(eb2, 0);
  ASSERT_EQ(::kill(eb2, SIGKILL), 0);

  const CliResult result = cli.finish(std::chrono::seconds(180));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const auto& f : stale_shm(shm_before, process_pids(read_file(out + "/summary.json")))) {
    ADD_FAILURE() << "stale /dev/shm/" << f;
  }

  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  const auto& faults = summary["faults"];
  // The schedule ran: kill then restart of fb3, from the scenario.
  ASSERT_EQ(faults["injected"].size(), 2u) << faults.dump();
  EXPECT_EQ(faults["injected"][0]["action"], "kill");
  EXPECT_EQ(faults["injected"][0]["robot"], "fb3");
  EXPECT_EQ(faults["injected"][0]["source"], "schedule");
  EXPECT_EQ(faults["injected"][1]["action"], "restart");
  const double killed_at = faults["injected"][0]["time"].get<double>();
  EXPECT_NEAR(killed_at, 20.0, 0.6);
  // Both exits were seen by the orchestrator, whoever caused them.
  std::set<std::string> exited;
  for (const auto& e : faults["agent_exits"]) exited.insert(e["robot"].get<std::string>());
  EXPECT_TRUE(exited.count("fb3")) << faults.dump();
  EXPECT_TRUE(exited.count("eb2")) << faults.dump();
  // The world marked them dead within about a second (realtime: simulated time is wall time), and fb3 back.
  double fb3_dead = -1, fb3_back = -1, eb2_dead = -1;
  for (const auto& e : faults["observed"]) {
    if (e["robot"] == "fb3" && e["event"] == "dead" && fb3_dead < 0) fb3_dead = e["time"].get<double>();
    if (e["robot"] == "fb3" && e["event"] == "alive") fb3_back = e["time"].get<double>();
    if (e["robot"] == "eb2" && e["event"] == "dead" && eb2_dead < 0) eb2_dead = e["time"].get<double>();
  }
  ASSERT_GT(fb3_dead, 0) << faults.dump();
  EXPECT_LE(fb3_dead - killed_at, 1.3);
  ASSERT_GT(eb2_dead, 0) << faults.dump();
  EXPECT_LE(eb2_dead - 10.0, 1.6);  // killed right after t = 10 s
  EXPECT_GT(fb3_back, fb3_dead);

  const orchestrator::Trajectories t = orchestrator::read_poses_csv(out + "/poses.csv");
  // While fb3 is dead its robot stands still and is logged dead; the other three still form a line.
  const auto& fb3_a = row_at(t, "fb3", fb3_dead + 0.5);
  const auto& fb3_b = row_at(t, "fb3", 29.5);
  EXPECT_FALSE(fb3_a.alive);
  EXPECT_NEAR(fb3_a.x, fb3_b.x, 0.02);
  EXPECT_NEAR(fb3_a.y, fb3_b.y, 0.02);
  std::vector<Eigen::Vector2d> three;
  for (const char* id : {"fb0", "fb1", "fb2"}) {
    const auto& r = row_at(t, id, 29.5);
    three.emplace_back(r.x, r.y);
  }
  const auto partial = orchestrator::line_metrics(three, 1.0);
  EXPECT_LT(partial.rms_distance, 0.05);
  EXPECT_LT(partial.max_spacing_error, 0.10);
  // At the end fb3 is back in the line, and the three live eye-bots share the circle at 120 degrees.
  std::vector<Eigen::Vector2d> four;
  for (const char* id : {"fb0", "fb1", "fb2", "fb3"}) {
    const auto& r = t.by_robot.at(id).back();
    EXPECT_TRUE(r.alive) << id;
    four.emplace_back(r.x, r.y);
  }
  const auto line = orchestrator::line_metrics(four, 1.0);
  EXPECT_LT(line.rms_distance, 0.05);
  EXPECT_LT(line.max_spacing_error, 0.10);
  std::vector<Eigen::Vector3d> circle;
  for (const char* id : {"eb0", "eb1", "eb3"}) {
    const auto& r = t.by_robot.at(id).back();
    circle.emplace_back(r.x, r.y, r.z);
  }
  const auto cm = orchestrator::circle_metrics(circle, {0, 0}, 3.0);
  EXPECT_LT(cm.max_gap_error * 180 / M_PI, 10.0);
  EXPECT_LT(cm.radius_spread, 0.05);
  EXPECT_LT(cm.max_altitude_error, 0.1);
  // The dead eye-bot landed.
  const auto& eb2_end = t.by_robot.at("eb2").back();
  EXPECT_FALSE(eb2_end.alive);
  EXPECT_LT(eb2_end.z, 0.05);
}

}  // namespace
}  // namespace swarm::testing
