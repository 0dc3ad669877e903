// `swarm report DIR` on a hand-made run directory (synthetic_run.hpp): the real `swarm` binary runs the real
// plotting script with /usr/bin/python3. It starts processes (swarm, then python), but no swarm and no DDS.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "orchestrator/process.hpp"
#include "orchestrator/summary.hpp"
#include "orchestrator/timeline.hpp"
#include "synthetic_run.hpp"

namespace swarm::orchestrator {
namespace {

namespace fs = std::filesystem;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("swarm_test_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// poses.csv by hand, then metrics.csv and summary.json as `swarm run` writes them.
fs::path synthetic_run_dir(const std::string& name) {
  const fs::path dir = fresh_dir(name);
  testing::write_synthetic_poses((dir / "poses.csv").string());
  const scenario::Scenario s = scenario::load_scenario(std::string(SWARM_SOURCE_DIR) + "/experiments/thesis.argos");
  const Trajectories t = read_poses_csv((dir / "poses.csv").string());
  const Timeline timeline = compute_timeline(formation_specs(s), t);
  write_metrics_csv(timeline, (dir / "metrics.csv").string());
  const nlohmann::json world = {{"mode", "lockstep"}, {"completed", true}, {"ticks", 200}, {"time", 20.0}};
  std::ofstream(dir / "summary.json") << make_summary(s, world, t, nlohmann::json::array(), timeline).dump(2);
  return dir;
}

struct Result {
  int exit_code = -1;
  std::string output;
};

// Runs argv (argv[0] a path) with stdout and stderr captured.
Result run(const std::vector<std::string>& argv, const fs::path& log) {
  ProcessGroup group;
  const std::size_t index = group.start("report", argv, log.string());
  EXPECT_TRUE(group.wait(index, std::chrono::milliseconds(120000))) << "timed out";
  Result r;
  if (group.child(index).exit) r.exit_code = group.child(index).exit->code;
  r.output = read_all(log.string());
  return r;
}

std::string swarm() { return std::string(SWARM_BIN_DIR) + "/swarm"; }

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(Report, DrawsThreeValidPngs) {
  const fs::path dir = synthetic_run_dir("ok");
  const Result r = run({swarm(), "report", dir.string()}, dir / "report.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");  // no warnings from matplotlib either
  for (const char* name : {"trajectories.png", "formation_error.png", "altitude.png"}) {
    const std::string png = read_all((dir / name).string());
    ASSERT_GT(png.size(), 24u) << name;
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << name;
    EXPECT_EQ(png.substr(12, 4), "IHDR") << name;
    // Width and height, big-endian at bytes 16 and 20: the figures are several hundred pixels each way.
    const auto be32 = [&png](std::size_t at) {
      return (static_cast<unsigned>(static_cast<unsigned char>(png[at])) << 24) |
             (static_cast<unsigned>(static_cast<unsigned char>(png[at + 1])) << 16) |
             (static_cast<unsigned>(static_cast<unsigned char>(png[at + 2])) << 8) |
             static_cast<unsigned>(static_cast<unsigned char>(png[at + 3]));
    };
    EXPECT_GE(be32(16), 600u) << name;
    EXPECT_GE(be32(20), 350u) << name;
    // A blank figure of that size compresses to a few kB; drawn curves, labels and legends take more.
    EXPECT_GT(png.size(), 15000u) << name;
  }
}

TEST(Report, MissingPythonIsOneLineAndFails) {
  const fs::path dir = synthetic_run_dir("nopython");
  const Result r = run({"/usr/bin/env", "SWARM_PYTHON=/nonexistent/python3", swarm(), "report", dir.string()},
                       dir / "report.log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("swarm: error: /nonexistent/python3 not found"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "trajectories.png"));
}

TEST(Report, MissingMatplotlibIsOneLineAndFails) {
  // python3 -S skips site-packages, where Debian's python3-matplotlib lives: Python without matplotlib.
  const fs::path dir = synthetic_run_dir("nompl");
  const fs::path wrapper = dir / "python-without-matplotlib";
  std::ofstream(wrapper) << "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n";
  ::chmod(wrapper.c_str(), 0755);
  const Result r = run({"/usr/bin/env", "SWARM_PYTHON=" + wrapper.string(), swarm(), "report", dir.string()},
                       dir / "report.log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("swarm: error: matplotlib is not installed"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "trajectories.png"));
}

TEST(Report, DirectoryWithoutARunIsBadInput) {
  const fs::path dir = fresh_dir("empty");
  const Result r = run({swarm(), "report", dir.string()}, fs::temp_directory_path() / "swarm_test_report_empty.log");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("poses.csv not found"), std::string::npos) << r.output;
}

TEST(Report, MalformedMetricsIsOneLineAndFails) {
  const fs::path dir = synthetic_run_dir("badcsv");
  std::ofstream(dir / "metrics.csv") << "time,tick,group,metric,value\n1,10,sdl,rms_distance,abc\n";
  const Result r = run({swarm(), "report", dir.string()}, dir / "report.log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("metrics.csv:2: malformed number"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace swarm::orchestrator
