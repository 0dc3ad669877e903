// `swarm run --report` end to end (real processes over real Fast DDS, like tests/integration): the post-run
// hook writes metrics.csv, adds convergence to summary.json and draws the three PNGs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <map>
#include <sstream>

#include "../integration/swarm_cli.hpp"

namespace swarm::testing {
namespace {

TEST(RunOutputs, ReportFlagWritesMetricsConvergenceAndPlots) {
  const std::string out = fresh_dir("run_outputs");
  const CliResult result = run_swarm({"run", source("experiments/thesis.argos"), "--out", out, "--duration", "8",
                                      "--quiet", "--domain", "220", "--report"},
                                     out + "/swarm.log", std::chrono::seconds(240));
  ASSERT_EQ(result.exit_code, 0) << result.output;

  // metrics.csv: the long format, and its last line sample agrees with summary.json's final-tick metrics.
  std::istringstream csv(read_file(out + "/metrics.csv"));
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line, "time,tick,group,metric,value");
  std::map<std::string, std::pair<unsigned, double>> last;  // "group/metric" -> (tick, value) of the last row
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string time, tick, group, metric, value;
    std::getline(fields, time, ',');
    std::getline(fields, tick, ',');
    std::getline(fields, group, ',');
    std::getline(fields, metric, ',');
    std::getline(fields, value, ',');
    last[group + "/" + metric] = {static_cast<unsigned>(std::stoul(tick)), std::stod(value)};
    ++rows;
  }
  EXPECT_GT(rows, 80u * 8u);  // 81 samples (every 0.1 s over 8 s) x at least 8 metrics
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  const auto& sdl = summary["formation"]["sdl"];
  const auto& ebc = summary["formation"]["ebc"];
  EXPECT_EQ(last.at("sdl/rms_distance").first, 80u);
  EXPECT_NEAR(last.at("sdl/rms_distance").second, sdl["rms_distance_to_line"].get<double>(), 1e-7);
  EXPECT_NEAR(last.at("sdl/max_spacing_error").second, sdl["max_spacing_error"].get<double>(), 1e-7);
  EXPECT_NEAR(last.at("ebc/radius_spread").second, ebc["radius_spread"].get<double>(), 1e-7);
  EXPECT_NEAR(last.at("ebc/max_altitude_error").second, ebc["max_altitude_error"].get<double>(), 1e-7);
  EXPECT_TRUE(last.count("foot-bots/collisions"));

  // Convergence: the eye-bots take off to 3 m (about 4 s) and spread to 1.5 m within the 8 s.
  ASSERT_TRUE(ebc["convergence_time"].is_number()) << ebc.dump();
  EXPECT_GT(ebc["convergence_time"].get<double>(), 3.0);
  EXPECT_LT(ebc["convergence_time"].get<double>(), 8.0);
  EXPECT_TRUE(sdl.contains("convergence_time"));
  EXPECT_TRUE(sdl.contains("overshoot"));
  EXPECT_TRUE(summary.contains("foot_bot_contacts"));
  EXPECT_EQ(summary["arena"]["boxes"].size(), 4u);

  for (const char* name : {"trajectories.png", "formation_error.png", "altitude.png"}) {
    const std::string png = read_file(out + "/" + name);
    ASSERT_GT(png.size(), 15000u) << name;
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << name;
  }
}

}  // namespace
}  // namespace swarm::testing
