// The formations beyond the thesis scenario, end to end as real processes over Fast DDS in lockstep: the
// 19-robot hexagonal lattice, the 12-robot circle and leader following, each from its experiments/ file at its
// own seed. Each must converge within the bound written in docs/behaviours.md, judged on the metrics of
// summary.json and metrics.csv (docs/output.md), finish with exit 0 and leave no process or /dev/shm file
// behind. The runs are cut to a little more than their bound (--duration) to keep the suite's wall time small.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

// metrics.csv, as (group, metric) -> samples in time order.
struct Sample {
  double time;
  double value;
};
using MetricsCsv = std::map<std::pair<std::string, std::string>, std::vector<Sample>>;

MetricsCsv read_metrics_csv(const std::string& path) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time,tick,group,metric,value");
  MetricsCsv out;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    if (fields.size() != 5) {
      ADD_FAILURE() << path << ": malformed row '" << line << "'";
      continue;
    }
    out[{fields[2], fields[3]}].push_back({std::stod(fields[0]), std::stod(fields[4])});
  }
  return out;
}

// From metrics.csv alone: the first sample time after which every band metric of `group` stays under its
// threshold to the end (docs/output.md's convergence time), recomputed independently of summary.json.
std::optional<double> convergence_from_csv(const MetricsCsv& csv, const std::string& group,
                                           const std::map<std::string, double>& band) {
  std::optional<double> since;
  std::size_t samples = 0;
  for (const auto& [metric, threshold] : band) {
    const auto it = csv.find({group, metric});
    if (it == csv.end()) return std::nullopt;
    if (samples == 0) samples = it->second.size();
    if (it->second.size() != samples) return std::nullopt;  // a metric without a value at some sample
  }
  if (samples == 0) return std::nullopt;
  // Walk back from the last sample while every metric is in band.
  std::size_t first = samples;
  while (first > 0) {
    bool in_band = true;
    for (const auto& [metric, threshold] : band) in_band = in_band && csv.at({group, metric})[first - 1].value < threshold;
    if (!in_band) break;
    --first;
  }
  if (first < samples) since = csv.at({group, band.begin()->first})[first].time;
  return since;
}

struct Behaviour {
  std::string scenario;    // under experiments/
  std::string group;       // its formation group (controller definition id)
  std::size_t robots;
  double duration;         // s, simulated: the run is cut here
  double bound;            // s, the documented convergence bound (docs/behaviours.md)
  int domain_offset;
};

struct BehaviourRun {
  nlohmann::json summary;
  nlohmann::json formation;  // summary["formation"][group]
  MetricsCsv metrics;
};

// Runs a behaviour, checks the processes and what they left behind, and returns its outputs.
BehaviourRun run_behaviour(const Behaviour& b) {
  BehaviourRun run;
  const std::string out = fresh_dir(b.group);
  const auto shm_before = shm_files();
  const int domain = test_domain(b.domain_offset);
  // Simple discovery whatever the size (`--discovery auto` would start a server above 16 robots; that path is
  // ThesisRun.WithADiscoveryServerEveryProcessLeavesCleanly's).
  const CliResult result = run_swarm({"run", source("experiments/" + b.scenario), "--out", out, "--duration",
                                      std::to_string(b.duration), "--domain", std::to_string(domain), "--discovery",
                                      "simple", "--quiet"},
                                     out + "/swarm.log");
  EXPECT_EQ(result.exit_code, 0) << result.output;

  // One world and one agent process per robot, all children of the orchestrator (summary.json lists every
  // process it started), each gone and having exited 0. Counted afterwards, not while the run goes: a lockstep
  // run of 60 simulated s can be over in a second, before an observer's DDS participant has even matched.
  run.summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  const auto processes = expect_clean_exits(run.summary);
  EXPECT_EQ(processes.count("world"), 1u);
  EXPECT_EQ(processes.size(), b.robots + 1);  // the world and one agent per robot, by name
  for (const auto& f : stale_shm(shm_before, pids_of(processes))) ADD_FAILURE() << "stale /dev/shm/" << f;

  run.metrics = read_metrics_csv(out + "/metrics.csv");
  EXPECT_EQ(run.summary["mode"], "lockstep");
  EXPECT_TRUE(run.summary["completed"].get<bool>());
  EXPECT_EQ(run.summary["ticks"].get<long>(), std::lround(b.duration * 10));  // 10 ticks/s
  EXPECT_EQ(run.summary["robots"].size(), b.robots);
  for (const auto& r : run.summary["robots"]) EXPECT_TRUE(r["alive"].get<bool>()) << r["id"];
  // A command missed at the lockstep barrier (a host too busy for the 1 s tick deadline, e.g. while another
  // suite runs) makes this a slightly different run than its seed's; the formation must converge anyway, so it
  // is reported, not failed. Bit-identical reruns are test_golden_trajectory's and test_thesis_run's to check.
  if (run.summary["messages"]["missed_commands"] != 0) {
    std::cout << b.scenario << ": " << run.summary["messages"]["missed_commands"] << " missed commands\n";
  }
  run.formation = run.summary["formation"][b.group];

  // Converged within the bound, and summary.json's convergence time is what metrics.csv says.
  EXPECT_FALSE(run.formation.is_null()) << run.summary["formation"].dump();
  if (run.formation.is_null()) return run;
  const auto band = run.formation["convergence_thresholds"].get<std::map<std::string, double>>();
  EXPECT_FALSE(band.empty());
  EXPECT_FALSE(run.formation["convergence_time"].is_null()) << "never converged: " << run.formation.dump();
  if (run.formation["convergence_time"].is_null()) return run;
  const double converged = run.formation["convergence_time"].get<double>();
  std::cout << b.scenario << ": converged at " << converged << " s (bound " << b.bound << " s)\n";
  EXPECT_LT(converged, b.bound) << run.formation.dump();
  const std::optional<double> from_csv = convergence_from_csv(run.metrics, b.group, band);
  EXPECT_TRUE(from_csv.has_value()) << "metrics.csv does not end in band";
  if (from_csv) {
    EXPECT_NEAR(*from_csv, converged, 1e-6);
  }
  return run;
}

// The last value of (group, metric) in metrics.csv.
double last(const BehaviourRun& run, const std::string& group, const std::string& metric) {
  const auto it = run.metrics.find({group, metric});
  if (it == run.metrics.end() || it->second.empty()) {
    ADD_FAILURE() << "metrics.csv has no " << group << "/" << metric;
    return std::nan("");
  }
  return it->second.back().value;
}

TEST(Behaviours, NineteenFootBotsFormAHexagonalLattice) {
  const BehaviourRun run = run_behaviour({"lattice19.argos", "sdlat", 19, 40, 30, 11});
  const nlohmann::json& f = run.formation;
  ASSERT_FALSE(f.is_null());
  EXPECT_EQ(f["formation"], "lattice");
  EXPECT_EQ(f["robots"], 19);
  // A finished 19-robot hexagon has 42 unit links (30 interior, 12 on the rim); a lattice of 19 from random
  // starts need not be the hexagon, but every robot is in it and the links are near d0.
  EXPECT_GE(f["links"].get<int>(), 30);
  EXPECT_LT(f["mean_link_error"].get<double>(), 0.05);
  EXPECT_LT(f["max_link_error"].get<double>(), 0.15);
  EXPECT_DOUBLE_EQ(f["well_linked_fraction"].get<double>(), 1.0);
  EXPECT_NEAR(last(run, "sdlat", "link_error"), f["mean_link_error"].get<double>(), 1e-6);
  EXPECT_EQ(run.summary["foot_bot_contacts"]["collisions"], 0);
}

TEST(Behaviours, TwelveFootBotsSpreadEvenlyOnACircle) {
  const BehaviourRun run = run_behaviour({"circle12.argos", "sdc", 12, 30, 20, 12});
  const nlohmann::json& f = run.formation;
  ASSERT_FALSE(f.is_null());
  EXPECT_EQ(f["formation"], "circle");
  EXPECT_EQ(f["robots"], 12);
  EXPECT_NEAR(f["mean_radius"].get<double>(), 2.0, 0.1);
  EXPECT_LT(f["radius_spread"].get<double>(), 0.05);
  EXPECT_LT(f["max_angular_gap_error_deg"].get<double>(), 10.0);  // of the ideal 30 degree gaps
  EXPECT_NEAR(last(run, "sdc", "radius_spread"), f["radius_spread"].get<double>(), 1e-6);
  EXPECT_NEAR(last(run, "sdc", "max_gap_error_deg"), f["max_angular_gap_error_deg"].get<double>(), 1e-6);
  EXPECT_EQ(run.summary["foot_bot_contacts"]["collisions"], 0);
}

TEST(Behaviours, FollowersFormUpAroundTheLeaderAndComeAlong) {
  // The leader waits 30 s, ramps up for 10 s, then drives at 0.1 m/s; the run is cut at 60 s, 20 s into the
  // cruise, so the formation must have formed and kept its links while moving (convergence is "in band from
  // then to the end").
  const BehaviourRun run = run_behaviour({"leader_following.argos", "sdleader", 7, 60, 10, 13});
  const nlohmann::json& f = run.formation;
  ASSERT_FALSE(f.is_null());
  EXPECT_EQ(f["formation"], "leader");
  EXPECT_EQ(f["leader"], "fb0");
  EXPECT_EQ(f["robots"], 7);
  EXPECT_LT(f["max_link_error"].get<double>(), 0.10);
  EXPECT_LT(f["mean_link_error"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(f["detached_fraction"].get<double>(), 0.0);
  // The leader drove 0.5 m of ramp and 2 m of cruise; the followers came along.
  EXPECT_NEAR(f["leader_travel"].get<double>(), 0.5 * 0.01 * 10 * 10 + 0.1 * 20, 0.1);
  EXPECT_GT(f["followers_travel"].get<double>(), 0.6 * f["leader_travel"].get<double>());
  EXPECT_NEAR(last(run, "sdleader", "max_link_error"), f["max_link_error"].get<double>(), 1e-6);
  EXPECT_EQ(run.summary["foot_bot_contacts"]["collisions"], 0);
}

}  // namespace
}  // namespace swarm::testing
