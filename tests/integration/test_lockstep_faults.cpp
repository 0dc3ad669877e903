// Scheduled faults in lockstep, with real processes: the world stops at its fault gate before each tick with
// faults due (world/server/fault_gate.hpp), so each fault happens at its tick however fast the world runs, and a
// rerun with the same seed is identical, faults included. The thesis with fb3's agent killed at 10 s and
// restarted at 20 s, and fb1's stopped at 15 s and continued at 25 s; liveliness_timeout 1 s at 10 ticks/s.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "orchestrator/trajectory.hpp"
#include "scenario/scenario.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

std::string thesis_with(const std::string& dir, const std::string& name, const std::string& faults) {
  std::string text = read_file(source("experiments/thesis.argos"));
  const std::string anchor = "</cosimulation>";
  const auto at = text.find(anchor);
  if (at == std::string::npos) throw std::runtime_error("thesis.argos has no <cosimulation>");
  text.insert(at, "<faults>" + faults + "</faults>\n");
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string thesis_with_faults(const std::string& dir) {
  return thesis_with(dir, "thesis_lockstep_faults.argos", R"(
      <fault time="10" action="kill" robot="fb3"/>
      <fault time="15" action="stop" robot="fb1"/>
      <fault time="20" action="restart" robot="fb3"/>
      <fault time="25" action="cont" robot="fb1"/>)");
}

// What must be the same in two runs of one seed: all but the wall-clock moments and the process ids.
nlohmann::json without_wall_clock(const nlohmann::json& j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [key, value] : j.items()) {
      if (key != "wall_time" && key != "pid") out[key] = without_wall_clock(value);
    }
    return out;
  }
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j) out.push_back(without_wall_clock(v));
    return out;
  }
  return j;
}

// The first tick of `event` for `robot` in world_result.json's events, or -1.
long long first_event(const nlohmann::json& events, const std::string& robot, const std::string& event) {
  for (const auto& e : events) {
    if (e["robot"] == robot && e["event"] == event) return e["tick"].get<long long>();
  }
  return -1;
}

struct RunResult {
  std::string out;
  nlohmann::json summary, world;
  std::string poses;
};

RunResult run_once(const std::string& name, const std::string& scenario, int domain, const std::string& duration = "40") {
  RunResult run;
  run.out = fresh_dir(name);
  const auto shm_before = shm_files();
  const CliResult r = run_swarm({"run", scenario, "--out", run.out, "--duration", duration, "--mode", "lockstep",
                                 "--domain", std::to_string(domain), "--quiet"},
                                run.out + "/swarm.log", std::chrono::seconds(240));
  EXPECT_EQ(r.exit_code, 0) << r.output << read_file(run.out + "/logs/world.log");
  const std::string summary_text = read_file(run.out + "/summary.json");
  for (const auto& f : stale_shm(shm_before, process_pids(summary_text))) ADD_FAILURE() << "stale /dev/shm/" << f;
  run.summary = nlohmann::json::parse(summary_text);
  run.world = nlohmann::json::parse(read_file(run.out + "/world_result.json"));
  run.poses = read_file(run.out + "/poses.csv");
  return run;
}

TEST(LockstepFaults, ScheduledFaultsHappenAtTheirTickAndARerunIsIdentical) {
  const std::string dir = fresh_dir("lockstep_faults");
  const std::string scenario = thesis_with_faults(dir);
  const int domain = test_domain(31);
  const RunResult first = run_once("lockstep_faults_1", scenario, domain);
  ASSERT_FALSE(HasFailure());

  EXPECT_TRUE(first.summary["completed"].get<bool>());
  EXPECT_EQ(first.summary["ticks"], 400);
  // Nobody missed the barrier: this is the seed's deterministic run.
  EXPECT_EQ(first.summary["messages"]["missed_commands"], 0);

  // Every fault was applied at its tick, in schedule order.
  const auto& injected = first.summary["faults"]["injected"];
  ASSERT_EQ(injected.size(), 4u) << injected.dump();
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"kill", "fb3"}, {"stop", "fb1"}, {"restart", "fb3"}, {"cont", "fb1"}};
  const std::vector<int> ticks = {100, 150, 200, 250};
  for (std::size_t f = 0; f < expected.size(); ++f) {
    EXPECT_EQ(injected[f]["action"], expected[f].first) << f;
    EXPECT_EQ(injected[f]["robot"], expected[f].second) << f;
    EXPECT_EQ(injected[f]["source"], "schedule") << f;
    EXPECT_EQ(injected[f]["tick"], ticks[f]) << f;
    EXPECT_DOUBLE_EQ(injected[f]["time"].get<double>(), ticks[f] / 10.0) << f;
  }
  // The killed agent's exit is dated by its fault's tick, not by when the orchestrator saw it.
  const auto& exits = first.summary["faults"]["agent_exits"];
  ASSERT_EQ(exits.size(), 1u) << exits.dump();
  EXPECT_EQ(exits[0]["robot"], "fb3");
  EXPECT_EQ(exits[0]["tick"], 100);

  // Dead exactly one liveliness timeout (1 s = 10 ticks) of simulated time after the kill or stop, alive again
  // at the restart or cont; nobody else died.
  const auto& events = first.world["events"];
  EXPECT_EQ(first_event(events, "fb3", "dead"), 110) << events.dump();
  EXPECT_EQ(first_event(events, "fb3", "alive"), 200) << events.dump();
  EXPECT_EQ(first_event(events, "fb1", "dead"), 160) << events.dump();
  EXPECT_EQ(first_event(events, "fb1", "alive"), 250) << events.dump();
  for (const auto& e : events) {
    if (e["event"] == "dead") {
      EXPECT_TRUE(e["robot"] == "fb3" || e["robot"] == "fb1") << e.dump();
    }
  }
  // poses.csv agrees, and both robots end alive.
  const orchestrator::Trajectories t = orchestrator::read_poses_csv(first.out + "/poses.csv");
  auto alive_at = [&t](const std::string& robot, double time) {
    for (const auto& r : t.by_robot.at(robot)) {
      if (r.time >= time - 1e-9) return r.alive;
    }
    return t.by_robot.at(robot).back().alive;
  };
  EXPECT_TRUE(alive_at("fb3", 10.9));
  EXPECT_FALSE(alive_at("fb3", 11.1));
  EXPECT_FALSE(alive_at("fb3", 19.9));
  EXPECT_TRUE(alive_at("fb3", 20.1));
  EXPECT_FALSE(alive_at("fb1", 16.1));
  EXPECT_TRUE(alive_at("fb1", 25.1));
  for (const auto& r : first.world["robots"]) EXPECT_TRUE(r["alive"].get<bool>()) << r["id"];

  // The same seed again: the same trajectories to the byte, and the same faults.
  const RunResult second = run_once("lockstep_faults_2", scenario, domain);
  ASSERT_FALSE(HasFailure());
  EXPECT_TRUE(first.poses == second.poses) << "poses.csv differ: " << first.out << " " << second.out;
  EXPECT_EQ(without_wall_clock(first.summary["faults"]), without_wall_clock(second.summary["faults"]));
}

// Chaos (faults drawn from the seed) over the whole run: each fault at its own tick, not all at the last one as
// when the orchestrator fired them from a status that a lockstep world outran; and again identical on a rerun.
TEST(LockstepFaults, ChaosFaultsHappenAtTheirTicksAndARerunIsIdentical) {
  const std::string dir = fresh_dir("lockstep_chaos");
  const std::string path = thesis_with(dir, "thesis_lockstep_chaos.argos", R"(
      <chaos action="kill" rate="0.15" start="5" end="50" restart_after="3"/>
      <chaos action="stop" rate="0.1" start="5" end="50" restart_after="2"/>)");
  const scenario::Scenario expanded = scenario::load_scenario(path);
  ASSERT_GE(expanded.faults.size(), 6u) << "the seed draws too few faults to test anything";
  const int domain = test_domain(33);
  const RunResult first = run_once("lockstep_chaos_1", path, domain, "60");
  ASSERT_FALSE(HasFailure());
  EXPECT_TRUE(first.summary["completed"].get<bool>());
  EXPECT_EQ(first.summary["messages"]["missed_commands"], 0);
  const auto& injected = first.summary["faults"]["injected"];
  ASSERT_EQ(injected.size(), expanded.faults.size()) << injected.dump();
  for (std::size_t f = 0; f < expanded.faults.size(); ++f) {
    EXPECT_EQ(injected[f]["robot"], expanded.faults[f].robot) << f;
    EXPECT_EQ(injected[f]["action"], scenario::to_string(expanded.faults[f].action)) << f;
    EXPECT_EQ(injected[f]["source"], "chaos") << f;
    EXPECT_EQ(injected[f]["tick"].get<std::uint64_t>(), scenario::fault_tick(expanded.faults[f].time, 10)) << f;
  }

  const RunResult second = run_once("lockstep_chaos_2", path, domain, "60");
  ASSERT_FALSE(HasFailure());
  EXPECT_TRUE(first.poses == second.poses) << "poses.csv differ: " << first.out << " " << second.out;
  EXPECT_EQ(without_wall_clock(first.summary["faults"]), without_wall_clock(second.summary["faults"]));
}

// A fault at time 0 gates tick 0, before any agent has answered: the world has every agent connected by then, so
// this is the run's first fault, not a start-up failure (the orchestrator's start-up watch used to take fb3's
// scheduled death for one, and the gate went unanswered for its 10 s).
TEST(LockstepFaults, AFaultAtTimeZeroHappensAtTickZero) {
  const std::string dir = fresh_dir("lockstep_faults_t0");
  const std::string scenario = thesis_with(dir, "thesis_fault_at_0.argos", R"(
      <fault time="0" action="kill" robot="fb3"/>
      <fault time="2" action="restart" robot="fb3"/>)");
  const RunResult run = run_once("lockstep_faults_t0_run", scenario, test_domain(35), "5");
  ASSERT_TRUE(run.summary["completed"].get<bool>()) << read_file(run.out + "/swarm.log");
  const auto& injected = run.summary["faults"]["injected"];
  ASSERT_EQ(injected.size(), 2u) << injected.dump();
  EXPECT_EQ(injected[0]["action"], "kill");
  EXPECT_EQ(injected[0]["tick"], 0);
  EXPECT_EQ(injected[1]["action"], "restart");
  EXPECT_EQ(injected[1]["tick"], 20);
  EXPECT_EQ(first_event(run.world["events"], "fb3", "dead"), 10);  // 1 s of liveliness at 10 ticks/s
}

}  // namespace
}  // namespace swarm::testing
