// Network impairment between the agents and the world (world/server/network_link.hpp), end to end: the thesis
// scenario as real processes over Fast DDS, with lossy, slow links on every robot.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <set>
#include <nlohmann/json.hpp>

#include "orchestrator/metrics.hpp"
#include "orchestrator/trajectory.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

// experiments/thesis.argos with `links` as its <cosimulation><network>, written into `dir`.
std::string thesis_with_network(const std::string& dir, const std::string& links) {
  std::string text = read_file(source("experiments/thesis.argos"));
  const auto end = text.find("</cosimulation>");
  EXPECT_NE(end, std::string::npos);
  text.insert(end, "<network>" + links + "</network>\n");
  const std::string path = dir + "/thesis_impaired.argos";
  std::ofstream(path) << text;
  return path;
}

// The final formation, from poses.csv: the line of foot-bots and the eye-bots' circle, as the thesis test judges it.
void expect_thesis_formation(const std::string& out) {
  const orchestrator::Trajectories t = orchestrator::read_poses_csv(out + "/poses.csv");
  ASSERT_EQ(t.by_robot.size(), 8u);
  std::vector<Eigen::Vector2d> line;
  std::vector<Eigen::Vector3d> circle;
  for (const auto& [id, rows] : t.by_robot) {
    EXPECT_TRUE(rows.back().alive) << id;
    if (rows.back().kind == "foot-bot") line.emplace_back(rows.back().x, rows.back().y);
    if (rows.back().kind == "eye-bot") circle.emplace_back(rows.back().x, rows.back().y, rows.back().z);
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
}

// Fast DDS files a run left behind that are certainly its own, so that a colleague's run on the same machine
// cannot fail this test: ports of the run's DDS domain (RTPS ports of domain d are 7400 + 250 d + [0, 250)) and
// data-sharing segments of its processes (bytes 4-5 of the GUID prefix: the pid's low 16 bits, shm_cleanup.hpp).
std::vector<std::string> stale_shm_of_run(const std::set<std::string>& before, int domain,
                                          const nlohmann::json& processes) {
  std::vector<std::string> out;
  const std::regex port("^(sem\\.)?fastrtps_port([0-9]{1,5}).*");
  const std::regex datasharing("^fast_datasharing_(?:[0-9a-f]{2}\\.){4}([0-9a-f]{2})\\.([0-9a-f]{2})\\..*");
  for (const std::string& name : shm_files()) {
    if (before.count(name)) continue;
    std::smatch m;
    if (std::regex_match(name, m, port)) {
      const int number = std::stoi(m[2].str());
      if (number >= 7400 + 250 * domain && number < 7400 + 250 * (domain + 1)) out.push_back(name);
    } else if (std::regex_match(name, m, datasharing)) {
      const unsigned bits = std::stoul(m[1].str(), nullptr, 16) | (std::stoul(m[2].str(), nullptr, 16) << 8);
      for (const auto& process : processes) {
        if ((process["pid"].get<unsigned>() & 0xffffu) == bits) out.push_back(name);
      }
    }
  }
  return out;
}

// `dropped` of `sent` is a binomial draw with probability p: within 5 standard deviations (a false alarm about
// once in 3.5 million runs).
void expect_binomial(std::uint64_t dropped, std::uint64_t sent, double p, const std::string& what) {
  ASSERT_GT(sent, 0u) << what;
  const double n = static_cast<double>(sent);
  const double sigma = std::sqrt(n * p * (1 - p));
  EXPECT_NEAR(static_cast<double>(dropped), n * p, 5 * sigma) << what << ": " << dropped << " of " << sent;
}

// Each robot's counters are consistent and show its loss; the totals are the sums.
void expect_link_counters(const nlohmann::json& summary, const char* direction, double loss, double delay) {
  std::uint64_t sent = 0, dropped = 0;
  for (const auto& robot : summary["robots"]) {
    const auto& link = robot["network"][direction];
    const std::string what = robot["id"].get<std::string>() + " " + direction;
    EXPECT_EQ(link["impaired"].get<bool>(), loss > 0 || delay > 0) << what;
    const auto s = link["sent"].get<std::uint64_t>(), d = link["dropped"].get<std::uint64_t>();
    EXPECT_EQ(s, d + link["delivered"].get<std::uint64_t>() + link["in_flight"].get<std::uint64_t>()) << what;
    expect_binomial(d, s, loss, what);
    EXPECT_EQ(link["delayed"].get<std::uint64_t>(), delay > 0 ? link["delivered"].get<std::uint64_t>() : 0u) << what;
    EXPECT_NEAR(link["mean_added_delay"].get<double>(), delay, 1e-9) << what;
    sent += s;
    dropped += d;
  }
  const auto& total = summary["messages"]["network"][direction];
  EXPECT_EQ(total["sent"].get<std::uint64_t>(), sent) << direction;
  EXPECT_EQ(total["dropped"].get<std::uint64_t>(), dropped) << direction;
  expect_binomial(dropped, sent, loss, std::string("all robots ") + direction);
}

// 20 % command loss plus 50 ms command latency on every robot, on the wall clock: the swarm still converges.
// Measured (seed 124): the line enters its convergence band at 29.8 s instead of 14 s without impairment, and a
// transient around 35-40 s has settled by 45 s; 50 s leaves a margin. The test takes about 55 s of wall time.
TEST(NetworkImpairment, RealtimeSwarmConvergesThroughCommandLossAndLatency) {
  const std::string out = fresh_dir("net_realtime");
  const auto shm_before = shm_files();
  const std::string scenario =
      thesis_with_network(out, R"(<link robot="*" direction="commands" loss="0.2" latency="0.05"/>)");
  const int domain = test_domain(11);
  const CliResult result = run_swarm({"run", scenario, "--out", out, "--mode", "realtime", "--duration", "50",
                                      "--quiet", "--domain", std::to_string(domain)},
                                     out + "/swarm.log");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  ASSERT_EQ(summary["processes"].size(), 9u);
  for (const auto& f : stale_shm_of_run(shm_before, domain, summary["processes"])) ADD_FAILURE() << "stale /dev/shm/" << f;

  EXPECT_EQ(summary["mode"], "realtime");
  EXPECT_EQ(summary["ticks"], 500);
  expect_thesis_formation(out);
  expect_link_counters(summary, "commands", 0.2, 0.05);
  expect_link_counters(summary, "sensors", 0.0, 0.0);
  // At most one command per tick went through each robot's link; on a busy machine agents miss some ticks.
  for (const auto& robot : summary["robots"]) {
    EXPECT_LE(robot["network"]["commands"]["sent"].get<int>(), 500);
    EXPECT_GT(robot["network"]["commands"]["sent"].get<int>(), 250);
  }
}

// Lockstep through lossy, slow links in both directions: two runs with the same seed are byte-identical, a lost
// reading releases the barrier at once (no tick waits out its deadline), and the swarm converges.
TEST(NetworkImpairment, LockstepImpairedRunsAreByteIdenticalAndConverge) {
  const std::string a = fresh_dir("net_lockstep_a"), b = fresh_dir("net_lockstep_b");
  const std::string links = R"(<link robot="*" direction="sensors" loss="0.05"/>
      <link robot="*" direction="commands" loss="0.2" latency="0.05"/>)";
  for (const std::string& dir : {a, b}) {
    const CliResult r = run_swarm({"run", thesis_with_network(dir, links), "--out", dir, "--duration", "60", "--quiet",
                                   "--domain", std::to_string(test_domain(12))},
                                  dir + "/swarm.log");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const std::string poses = read_file(a + "/poses.csv");
  ASSERT_GT(poses.size(), 1000u);
  EXPECT_EQ(poses, read_file(b + "/poses.csv"));
  const auto summary = nlohmann::json::parse(read_file(a + "/summary.json"));
  const auto summary_b = nlohmann::json::parse(read_file(b + "/summary.json"));
  EXPECT_EQ(summary["messages"]["network"], summary_b["messages"]["network"]);  // the same draws
  EXPECT_EQ(summary["mode"], "lockstep");
  EXPECT_EQ(summary["ticks"], 600);
  EXPECT_EQ(summary["messages"]["missed_commands"], 0);  // lost readings never left the barrier waiting
  // A tick that waited out its 1 s deadline for each of the ~240 lost readings would take minutes.
  EXPECT_LT(summary["wall_time"].get<double>(), 60.0);
  expect_thesis_formation(a);
  expect_link_counters(summary, "sensors", 0.05, 0.0);
  // Commands answer the readings that arrived: one per delivered reading, of which 20 % are lost.
  const auto& total = summary["messages"]["network"];
  EXPECT_EQ(total["commands"]["sent"], total["sensors"]["delivered"]);
  expect_link_counters(summary, "commands", 0.2, 0.05);
}

}  // namespace
}  // namespace swarm::testing
