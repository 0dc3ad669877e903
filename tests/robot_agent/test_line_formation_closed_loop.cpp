// Closed loop without the world server: 4 "spring_damper_line" controllers drive unicycles in the fake world of
// fake_world.hpp (exact readings, instantaneous wheels, contacts pushed apart, no occlusion unless asked), and must
// form a straight line with equal spacing d0 = 1 from random starts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/line_formation.hpp"
#include "tests/robot_agent/fake_world.hpp"

namespace swarm::agent {
namespace {

using fake::connected;
using fake::Impairments;
using fake::kBodyRadius;
using fake::kRabRange;
using fake::kTick;
using fake::random_starts;

Impairments impairments_from_environment() {
  Impairments impairments;
  if (const char* noise = std::getenv("SWARM_LINE_NOISE")) impairments.range_noise = std::stod(noise);
  if (const char* drop = std::getenv("SWARM_LINE_DROP")) impairments.drop = std::stod(drop);
  return impairments;
}

// The shared fake world driving spring_damper_line controllers. `parked`: bodies with no controller (a
// switched-off robot): they block, show on proximity, do not emit.
class FakeFootBotWorld : public fake::FakeFootBotWorld {
 public:
  FakeFootBotWorld(const std::vector<Pose2>& starts, const LineFormationParams& params,
                   const Impairments& impairments = {}, const std::vector<Pose2>& parked = {})
      : fake::FakeFootBotWorld(starts, factory(params), options(impairments, parked)) {}

 private:
  static fake::ControllerFactory factory(const LineFormationParams& params) {
    return [params](const ControllerContext& context) {
      return std::make_unique<LineFormationController>(params, context);
    };
  }
  static fake::WorldOptions options(const Impairments& impairments, const std::vector<Pose2>& parked) {
    fake::WorldOptions options;
    options.impairments = impairments;
    options.parked = parked;
    return options;
  }
};

struct LineMetrics {
  double rms_to_line = 0;   // m, to the total-least-squares line
  double worst_spacing_error = 0;  // max |spacing - d0| / d0 over the neighbour spacings along the line
};

LineMetrics line_metrics(const std::vector<Pose2>& poses, double d0) {
  const double n = static_cast<double>(poses.size());
  double cx = 0, cy = 0;
  for (const Pose2& p : poses) {
    cx += p.x / n;
    cy += p.y / n;
  }
  double sxx = 0, sxy = 0, syy = 0;
  for (const Pose2& p : poses) {
    sxx += (p.x - cx) * (p.x - cx);
    sxy += (p.x - cx) * (p.y - cy);
    syy += (p.y - cy) * (p.y - cy);
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);  // principal axis
  const double ux = std::cos(angle), uy = std::sin(angle);
  LineMetrics metrics;
  std::vector<double> along;
  double squares = 0;
  for (const Pose2& p : poses) {
    const double across = -(p.x - cx) * uy + (p.y - cy) * ux;
    squares += across * across;
    along.push_back((p.x - cx) * ux + (p.y - cy) * uy);
  }
  metrics.rms_to_line = std::sqrt(squares / n);
  std::sort(along.begin(), along.end());
  for (std::size_t i = 1; i < along.size(); ++i) {
    metrics.worst_spacing_error = std::max(metrics.worst_spacing_error, std::abs(along[i] - along[i - 1] - d0) / d0);
  }
  return metrics;
}

bool in_formation(const LineMetrics& metrics) {
  return metrics.rms_to_line < 0.05 && metrics.worst_spacing_error < 0.1;
}

struct RunResult {
  std::optional<double> converged_at;  // first time from which the formation held until the end
  LineMetrics final_metrics;
  std::vector<Pose2> final_poses;
  double closest_approach = 0;  // m, between body centres
};

// Runs for `duration` s; the convergence time is the first tick from which in_formation() held to the end.
RunResult run_line(const LineFormationParams& params, const std::vector<Pose2>& starts, double duration,
                   const Impairments& impairments = {}) {
  FakeFootBotWorld world(starts, params, impairments);
  RunResult result;
  const int ticks = static_cast<int>(std::lround(duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    world.tick();
    const LineMetrics metrics = line_metrics(world.alive_poses(), params.drive.d0);
    if (!in_formation(metrics)) {
      result.converged_at.reset();
    } else if (!result.converged_at) {
      result.converged_at = world.time();
    }
    result.final_metrics = metrics;
  }
  result.final_poses = world.poses();
  result.closest_approach = world.closest_approach();
  return result;
}

LineFormationParams with_drive(const SpringDamperParams& drive) {
  LineFormationParams params = default_line_formation_params();
  params.drive = drive;
  return params;
}

constexpr std::uint64_t kSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8};
// The formation must hold from kConverged to kDuration (so it is reached and kept, not passed through).
constexpr double kConverged = 60.0;
constexpr double kDuration = 90.0;

struct ParameterSet {
  const char* name;
  SpringDamperParams drive;
};

class LineClosedLoop : public ::testing::TestWithParam<int> {};

TEST_P(LineClosedLoop, FourFootBotsFormAnEquallySpacedLine) {
  const ParameterSet sets[] = {{"Table 3.1 set 1 (k 7, c 1)", default_spring_damper_params()},
                               {"Table 3.1 set 2 (k 15, c 1.5)", table_3_1_set_2_params()}};
  const ParameterSet& set = sets[GetParam()];
  for (const std::uint64_t seed : kSeeds) {
    const RunResult result = run_line(with_drive(set.drive), random_starts(seed, 4), kDuration);
    std::cout << set.name << " seed " << seed
              << (connected(random_starts(seed, 4), kRabRange) ? "" : " (disconnected start)") << ": converged at "
              << (result.converged_at ? std::to_string(*result.converged_at) + " s" : std::string("never"))
              << ", rms " << result.final_metrics.rms_to_line << " m, worst spacing error "
              << 100 * result.final_metrics.worst_spacing_error << " %\n";
    ASSERT_TRUE(result.converged_at.has_value()) << set.name << ", seed " << seed;
    EXPECT_LE(*result.converged_at, kConverged) << set.name << ", seed " << seed;
    EXPECT_LT(result.final_metrics.rms_to_line, 0.05);
    EXPECT_LT(result.final_metrics.worst_spacing_error, 0.1);
    EXPECT_GT(result.closest_approach, 2 * kBodyRadius) << "bodies touched, seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Table31, LineClosedLoop, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return param_info.param == 0 ? std::string("Set1") : std::string("Set2");
                         });

// When a robot of a finished line dies, its two neighbours link to each other and the line closes up.
TEST(LineClosedLoopFault, ChainClosesTheGapWhenARobotDies) {
  FakeFootBotWorld world(random_starts(1, 4), default_line_formation_params());
  for (int k = 0; k < static_cast<int>(kConverged / kTick); ++k) world.tick();
  ASSERT_TRUE(in_formation(line_metrics(world.alive_poses(), 1.0)));
  world.kill(1);
  for (int k = 0; k < static_cast<int>(kConverged / kTick); ++k) world.tick();
  const LineMetrics metrics = line_metrics(world.alive_poses(), 1.0);
  EXPECT_LT(metrics.rms_to_line, 0.05);
  EXPECT_LT(metrics.worst_spacing_error, 0.1);
}

// A lone foot-bot pulled hard toward the rendezvous point with a switched-off robot in the way stops short of
// it on proximity alone; without avoidance it drives into it.
TEST(LineClosedLoopAvoidance, StopsShortOfAParkedRobot) {
  LineFormationParams params = default_line_formation_params();
  params.k_gather = 2.0;  // far stronger than the default, to press the robot against the obstacle
  const std::vector<Pose2> start{{-2.0, 0.0, 0.0}};
  const std::vector<Pose2> parked{{-1.0, 0.0, 0.0}};
  FakeFootBotWorld avoiding(start, params, {}, parked);
  for (int k = 0; k < 300; ++k) avoiding.tick();
  EXPECT_GT(avoiding.closest_approach(), 2 * kBodyRadius + 0.02);
  EXPECT_LT(avoiding.poses()[0].x, -1.0 - 2 * kBodyRadius);  // still on its side

  params.k_avoid = 0;
  FakeFootBotWorld blind(start, params, {}, parked);
  for (int k = 0; k < 300; ++k) blind.tick();
  EXPECT_LE(blind.closest_approach(), 2 * kBodyRadius + 1e-9);
}

// Same starts, same actions: the closed loop is deterministic.
TEST(LineClosedLoopDeterminism, SameStartsGiveTheSameTrajectory) {
  const RunResult a = run_line(default_line_formation_params(), random_starts(3, 4), 20);
  const RunResult b = run_line(default_line_formation_params(), random_starts(3, 4), 20);
  for (std::size_t i = 0; i < a.final_poses.size(); ++i) {
    EXPECT_EQ(a.final_poses[i].x, b.final_poses[i].x);
    EXPECT_EQ(a.final_poses[i].y, b.final_poses[i].y);
    EXPECT_EQ(a.final_poses[i].yaw, b.final_poses[i].yaw);
  }
}

// The defaults with the Table 3.1 set's k and c, then SWARM_LINE_PARAMS (e.g. "drag=1 k_bend=2") on top,
// through the registry as a scenario's parameters would go.
LineFormationParams params_from_environment(const SpringDamperParams& drive) {
  const auto text_of = [](double value) {
    std::ostringstream out;
    out << std::setprecision(17) << value;
    return out.str();
  };
  Params given{{"k", text_of(drive.k)}, {"c", text_of(drive.c)}};
  if (const char* text = std::getenv("SWARM_LINE_PARAMS")) {
    std::istringstream words(text);
    std::string word;
    while (words >> word) {
      const auto equals = word.find('=');
      if (equals != std::string::npos) given[word.substr(0, equals)] = word.substr(equals + 1);
    }
  }
  return line_formation_params(resolve_params(*find_controller("spring_damper_line"), given));
}

// Not run by default: convergence times over many seeds, for tuning (--gtest_also_run_disabled_tests),
// with optional overrides in SWARM_LINE_PARAMS.
TEST(LineClosedLoopSweep, DISABLED_ConvergenceTimes) {
  for (int set = 0; set < 2; ++set) {
    const SpringDamperParams drive = set == 0 ? default_spring_damper_params() : table_3_1_set_2_params();
    const LineFormationParams params = params_from_environment(drive);
    int failures = 0;
    double worst = 0;
    std::vector<double> times;
    for (std::uint64_t seed = 1; seed <= 100; ++seed) {
      Impairments impairments = impairments_from_environment();
      impairments.seed = seed;
      const RunResult result = run_line(params, random_starts(seed, 4), 150, impairments);
      if (!result.converged_at || *result.converged_at > kConverged) {
        ++failures;
        std::cout << "set " << set + 1 << " seed " << seed
                  << (connected(random_starts(seed, 4), kRabRange) ? "" : " (disconnected start)") << ": "
                  << (result.converged_at ? std::to_string(*result.converged_at) : std::string("never"))
                  << " rms " << result.final_metrics.rms_to_line << " spacing "
                  << result.final_metrics.worst_spacing_error << "\n";
      } else {
        worst = std::max(worst, *result.converged_at);
        times.push_back(*result.converged_at);
      }
    }
    std::sort(times.begin(), times.end());
    double mean = 0;
    for (const double t : times) mean += t / static_cast<double>(times.size());
    std::cout << "set " << set + 1 << ": " << failures << " of 100 seeds not converged by " << kConverged
              << " s; worst converged " << worst << " s, median " << (times.empty() ? 0 : times[times.size() / 2])
              << " s, mean " << mean << " s\n";
  }
}

// Not run by default: one run's trajectory as CSV on stdout (SWARM_LINE_SEED, SWARM_LINE_SET = 1 or 2).
TEST(LineClosedLoopSweep, DISABLED_Trace) {
  const char* seed_text = std::getenv("SWARM_LINE_SEED");
  const char* set_text = std::getenv("SWARM_LINE_SET");
  const std::uint64_t seed = seed_text ? std::stoull(seed_text) : 1;
  const bool set_2 = set_text && std::string(set_text) == "2";
  const LineFormationParams params =
      params_from_environment(set_2 ? table_3_1_set_2_params() : default_spring_damper_params());
  FakeFootBotWorld world(random_starts(seed, 4), params);
  std::cout << "time,robot,x,y,yaw\n";
  for (int k = 0; k < 1500; ++k) {
    world.tick();
    for (std::size_t i = 0; i < world.poses().size(); ++i) {
      const Pose2& p = world.poses()[i];
      std::cout << world.time() << "," << i << "," << p.x << "," << p.y << "," << p.yaw << "\n";
    }
  }
}

}  // namespace
}  // namespace swarm::agent
