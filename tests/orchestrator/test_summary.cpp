// summary.json from a hand-made run of the thesis scenario (synthetic_run.hpp): the keys scripts depend on,
// and the convergence entries with their closed-form values.
#include "orchestrator/summary.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "synthetic_run.hpp"

namespace swarm::orchestrator {
namespace {

class SummaryOfSyntheticRun : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario = scenario::load_scenario(std::string(SWARM_SOURCE_DIR) + "/experiments/thesis.argos");
    // One file per process: ctest -j runs this fixture's tests side by side.
    const auto path = std::filesystem::temp_directory_path() /
                      ("swarm_test_summary_poses_" + std::to_string(::getpid()) + ".csv");
    testing::write_synthetic_poses(path.string());
    trajectories = read_poses_csv(path.string());
    std::filesystem::remove(path);
    world_result = {{"mode", "lockstep"}, {"completed", true}, {"ticks", 200}, {"time", 20.0},
                    {"wall_time", 2.0}, {"real_time_factor", 10.0}, {"robot_collisions", 0}};
  }
  scenario::Scenario scenario;
  Trajectories trajectories;
  nlohmann::json world_result;
};

TEST_F(SummaryOfSyntheticRun, KeepsEveryKeyAndAddsConvergence) {
  const nlohmann::json s = make_summary(scenario, world_result, trajectories, nlohmann::json::array());
  for (const char* key : {"scenario", "seed", "mode", "completed", "ticks", "simulated_time", "wall_time",
                          "real_time_factor", "robots", "formation", "messages", "robot_collisions",
                          "profile_ms_per_tick", "faults", "processes", "foot_bot_contacts", "arena"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  const nlohmann::json& line = s["formation"]["sdl"];
  for (const char* key : {"formation", "robots", "d0", "rms_distance_to_line", "mean_spacing", "max_spacing_error"}) {
    EXPECT_TRUE(line.contains(key)) << key;
  }
  EXPECT_EQ(line["formation"], "line");
  EXPECT_NEAR(line["convergence_time"].get<double>(), testing::kSyntheticLineConvergence, 1e-9);
  EXPECT_NEAR(line["band_entry_time"].get<double>(), testing::kSyntheticLineBandEntry, 1e-9);
  EXPECT_NEAR(line["overshoot"].get<double>(), 0.5 * std::exp(-3.3 / 2), 1e-5);
  EXPECT_NEAR(line["rebound"].get<double>(), 0.0, 1e-5);
  EXPECT_DOUBLE_EQ(line["convergence_thresholds"]["rms_distance"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(line["convergence_thresholds"]["max_spacing_error"].get<double>(), 0.10);

  const nlohmann::json& circle = s["formation"]["ebc"];
  for (const char* key : {"formation", "robots", "target_radius", "mean_radius", "radius_spread",
                          "max_angular_gap_error_deg", "target_altitude", "mean_altitude", "max_altitude_error",
                          "angular_speed"}) {
    EXPECT_TRUE(circle.contains(key)) << key;
  }
  EXPECT_NEAR(circle["convergence_time"].get<double>(), testing::kSyntheticCircleConvergence, 1e-9);
  EXPECT_NEAR(circle["angular_speed"].get<double>(), 0.2, 1e-4);
  EXPECT_FALSE(circle.contains("overshoot"));
  EXPECT_EQ(circle["convergence_thresholds"].size(), 4u);

  EXPECT_EQ(s["foot_bot_contacts"]["collisions"], 0);
  EXPECT_DOUBLE_EQ(s["foot_bot_contacts"]["distance"].get<double>(), 0.17);
  ASSERT_EQ(s["arena"]["boxes"].size(), 4u);
  EXPECT_EQ(s["arena"]["boxes"][0]["id"], "wall_north");
  ASSERT_TRUE(s["arena"]["cylinders"].is_array());
  EXPECT_TRUE(s["arena"]["cylinders"].empty());
  EXPECT_DOUBLE_EQ(s["arena"]["size"][0].get<double>(), 8.0);
}

// The world's network counters reach messages.network as they are (robots[] carries the per-robot ones).
TEST_F(SummaryOfSyntheticRun, CarriesTheNetworkCounters) {
  world_result["network"] = {{"commands", {{"sent", 100}, {"dropped", 21}, {"delivered", 79}}},
                             {"sensors", {{"sent", 100}, {"dropped", 0}, {"delivered", 100}}}};
  world_result["robots"] = {{{"id", "fb0"}, {"network", world_result["network"]}}};
  const nlohmann::json s = make_summary(scenario, world_result, trajectories, nlohmann::json::array());
  EXPECT_EQ(s["messages"]["network"], world_result["network"]);
  EXPECT_EQ(s["robots"][0]["network"]["commands"]["dropped"], 21);
  // A world that reports none (an older swarm_world) gives an empty object, not a missing key.
  world_result.erase("network");
  EXPECT_EQ(make_summary(scenario, world_result, trajectories, nlohmann::json::array())["messages"]["network"],
            nlohmann::json::object());
}

TEST_F(SummaryOfSyntheticRun, NeverConvergedIsNull) {
  // Cut the run at 2.5 s: neither group is in band at its end.
  TimelineOptions options;
  Trajectories early = trajectories;
  early.ticks.resize(26);
  early.times.resize(26);
  for (auto& [id, rows] : early.by_robot) rows.resize(26);
  const Timeline timeline = compute_timeline(formation_specs(scenario), early, options);
  const nlohmann::json s = make_summary(scenario, world_result, early, nlohmann::json::array(), timeline);
  EXPECT_TRUE(s["formation"]["sdl"]["convergence_time"].is_null());
  EXPECT_TRUE(s["formation"]["sdl"]["band_entry_time"].is_null());
  EXPECT_TRUE(s["formation"]["sdl"]["overshoot"].is_null());
  EXPECT_TRUE(s["formation"]["sdl"]["rebound"].is_null());
  EXPECT_TRUE(s["formation"]["ebc"]["convergence_time"].is_null());
}

// The agents' reports (swarm_agent --report) merged into robots[]: only this run's, null where there is none.
TEST(AgentReports, MergeIntoRobotsOnlyForThisRunsToken) {
  const auto dir = std::filesystem::temp_directory_path() / ("swarm_test_agent_reports_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& robot, const std::string& token, int wrong_token, int not_attached) {
    std::ofstream(dir / (robot + ".json"))
        << nlohmann::json{{"robot", robot},
                          {"run_token", token},
                          {"readings_ignored", wrong_token + not_attached},
                          {"readings_ignored_by", {{"wrong_token", wrong_token}, {"not_attached", not_attached}}}};
  };
  write("fb0", "00000000000000aa", 5, 2);
  write("fb1", "00000000000000bb", 9, 9);  // another run's, left in the same directory
  std::ofstream(dir / "fb2.json") << "{ not json";
  nlohmann::json summary = {{"robots", {{{"id", "fb0"}}, {{"id", "fb1"}}, {{"id", "fb2"}}, {{"id", "fb3"}}}}};
  merge_agent_reports(summary, dir.string(), "00000000000000aa");
  EXPECT_EQ(summary["robots"][0]["readings_ignored"], 7);
  EXPECT_EQ(summary["robots"][0]["readings_ignored_by"]["wrong_token"], 5);
  EXPECT_EQ(summary["robots"][0]["readings_ignored_by"]["not_attached"], 2);
  for (int i : {1, 2, 3}) {
    EXPECT_TRUE(summary["robots"][i]["readings_ignored"].is_null()) << summary["robots"][i];
    EXPECT_TRUE(summary["robots"][i]["readings_ignored_by"].is_null()) << summary["robots"][i];
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace swarm::orchestrator
