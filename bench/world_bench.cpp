// bench_world: the world alone (no DDS, no agent processes), stepped with the footbot_diffusion driver of
// bench/diffusion_driver.hpp, on the ARGoS-comparable scenarios experiments/diffusion_<N>.argos. Prints one
// row per scenario: ticks per second, the real-time factor and where the time of a tick went (the World's
// per-stage profile), and writes the same rows as CSV and JSON.
//
//   bench_world [SCENARIO.argos ...] [--ticks T] [--warmup W] [--max-seconds S] [--threads 1,2] [--csv FILE]
//               [--json FILE]
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/diffusion_driver.hpp"
#include "scenario/scenario.hpp"
#include "world/world.hpp"

#ifndef SWARM_BUILD_TYPE
#define SWARM_BUILD_TYPE "unknown"
#endif

namespace {

using Clock = std::chrono::steady_clock;
using swarm::world::StepProfile;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// CPU time of the whole process (all its threads), ms. Next to the wall-clock profile it shows when the machine
// was busy: on an idle machine a one-thread step's CPU time equals its wall time.
double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// CPU time the hypervisor gave to other guests while this machine's virtual CPUs wanted to run, summed over
// them (/proc/stat, "steal"), ms; 0 where the kernel does not count it. A run with much of it measured the
// host's load as well as the code.
double machine_steal_ms() {
  std::ifstream stat("/proc/stat");
  std::string cpu;
  unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  if (!(stat >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal) || cpu != "cpu") return 0;
  return static_cast<double>(steal) * 1000.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
}

struct Options {
  std::vector<std::string> scenarios;
  int ticks = 100;           // measured ticks per scenario (fewer if max_seconds runs out first)
  int warmup = 10;           // ticks stepped before measuring: the first contacts form, caches warm
  double max_seconds = 60;   // wall-time budget of the measured ticks of one scenario
  std::vector<int> threads{1};  // every scenario runs once per thread count
  std::string csv;
  std::string json;
};

struct Row {
  std::string scenario;
  std::size_t robots = 0;
  int ticks_per_second = 0;  // simulated
  int physics_iterations = 0;
  int threads = 1;
  double load_s = 0;         // load_scenario, including the placement of `distribute`
  double construct_s = 0;    // World construction, including tick 0's sensing
  int warmup = 0;
  int ticks = 0;             // measured
  double wall_s = 0;         // measured ticks: step() + driver
  StepProfile mean;          // per-stage ms, mean over the measured ticks
  double max_step_ms = 0;
  double step_cpu_ms = 0;    // mean process CPU ms of step() per tick
  double driver_ms = 0;      // mean ms of the diffusion driver per tick (not part of the world)
  double steal_fraction = 0; // of the machine's CPU time over the measured ticks, stolen by the hypervisor
  double rab_packets_per_robot = 0;  // delivered per robot per tick, measured ticks
  double rab_occluded_fraction = 0;  // occluded / in range, measured ticks
  std::uint64_t robot_collisions = 0;
  std::uint64_t state_hash = 0;      // of the final poses, readings and inboxes: equal hashes, identical runs

  double world_ticks_per_s() const { return 1000.0 / mean.step; }
  double real_time_factor() const { return world_ticks_per_s() / ticks_per_second; }
};

// FNV-1a over the bytes of every robot's pose, proximity readings and range-and-bearing inbox after the last
// tick. Two runs with the same scenario, ticks and driver must print the same hash whatever the thread count:
// the world is deterministic, and optimisations must not change its results.
class StateHash {
 public:
  template <typename T>
  void add(const T& value) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
    for (std::size_t i = 0; i < sizeof(T); ++i) hash_ = (hash_ ^ bytes[i]) * 0x100000001b3ULL;
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

std::uint64_t state_hash(const swarm::world::World& world) {
  StateHash hash;
  for (std::size_t i = 0; i < world.robot_count(); ++i) {
    const swarm::world::RobotPose pose = world.pose(i);
    hash.add(pose.x);
    hash.add(pose.y);
    hash.add(pose.z);
    hash.add(pose.yaw);
    if (world.robot(i).kind == swarm::scenario::RobotKind::FootBot) {
      for (double value : world.foot_bot_senses(i).proximity.value) hash.add(value);
      // Nothing without a camera, so the hashes of camera-less runs are those of before the camera.
      for (const swarm::world::Blob& blob : world.foot_bot_senses(i).camera) {
        hash.add(blob.distance);
        hash.add(blob.angle);
        hash.add(blob.r);
      }
    }
    for (const swarm::world::RabPacketOut& packet : world.rab_inbox(i)) {
      hash.add(packet.sender);
      hash.add(packet.range);
      hash.add(packet.horizontal_bearing);
      hash.add(packet.vertical_bearing);
      hash.add(packet.payload);
    }
  }
  return hash.value();
}

void accumulate(StepProfile& sum, const StepProfile& tick) {
  sum.commands += tick.commands;
  sum.physics += tick.physics;
  sum.sensing += tick.sensing;
  sum.media += tick.media;
  sum.step += tick.step;
}

Row run_scenario(const std::string& path, int threads, const Options& options) {
  Row row;
  row.scenario = path.substr(path.find_last_of('/') + 1);
  auto start = Clock::now();
  const swarm::scenario::Scenario scenario = swarm::scenario::load_scenario(path);
  row.load_s = seconds_since(start);
  if (scenario.controllers.size() != 1 || scenario.controllers[0].name != "footbot_diffusion") {
    throw std::runtime_error(path + ": the world benchmark expects one footbot_diffusion controller");
  }
  const swarm::bench::DiffusionParams diffusion = swarm::bench::diffusion_params(scenario.controllers[0]);
  row.robots = scenario.robots.size();
  row.ticks_per_second = scenario.experiment.ticks_per_second;
  row.physics_iterations = scenario.physics.iterations;
  row.threads = threads;

  swarm::world::WorldParams params = swarm::world::default_world_params();
  params.threads = threads;
  start = Clock::now();
  swarm::world::World world(scenario, params);
  row.construct_s = seconds_since(start);
  const double wheel_radius = params.drive.wheel_radius;

  for (int t = 0; t < options.warmup; ++t) {
    swarm::bench::drive_diffusion(diffusion, world, wheel_radius);
    world.step();
  }
  row.warmup = options.warmup;

  const swarm::world::RabStats rab_before = world.rab_stats();
  const std::uint64_t collisions_before = world.robot_collisions();
  double driver_ms = 0;
  const double steal_start = machine_steal_ms();
  start = Clock::now();
  while (row.ticks < options.ticks && (row.ticks == 0 || seconds_since(start) < options.max_seconds)) {
    const auto driver_start = Clock::now();
    swarm::bench::drive_diffusion(diffusion, world, wheel_radius);
    driver_ms += seconds_since(driver_start) * 1000.0;
    const double cpu_start = process_cpu_ms();
    world.step();
    row.step_cpu_ms += process_cpu_ms() - cpu_start;
    accumulate(row.mean, world.profile());
    row.max_step_ms = std::max(row.max_step_ms, world.profile().step);
    ++row.ticks;
  }
  row.wall_s = seconds_since(start);
  row.steal_fraction = (machine_steal_ms() - steal_start) /
                       (row.wall_s * 1000.0 * std::max(1u, std::thread::hardware_concurrency()));
  const double n = row.ticks;
  row.mean.commands /= n;
  row.mean.physics /= n;
  row.mean.sensing /= n;
  row.mean.media /= n;
  row.mean.step /= n;
  row.driver_ms = driver_ms / n;
  row.step_cpu_ms /= n;
  const swarm::world::RabStats& rab = world.rab_stats();
  row.rab_packets_per_robot =
      static_cast<double>(rab.delivered - rab_before.delivered) / (n * static_cast<double>(row.robots));
  const auto in_range = static_cast<double>(rab.in_range - rab_before.in_range);
  row.rab_occluded_fraction = in_range > 0 ? static_cast<double>(rab.occluded - rab_before.occluded) / in_range : 0;
  row.robot_collisions = world.robot_collisions() - collisions_before;
  row.state_hash = state_hash(world);
  return row;
}

std::string hex(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

void print_header() {
  std::printf("%-22s %6s %3s %6s %9s %7s %9s | %8s %8s %8s %8s | %8s %7s %6s %6s %6s %16s\n", "scenario", "robots",
              "thr", "ticks", "ticks/s", "RTF", "step ms", "commands", "physics", "sensing", "media", "cpu ms",
              "driver", "rab/rb", "occl", "steal", "state hash");
}

void print_row(const Row& r) {
  std::printf(
      "%-22s %6zu %3d %6d %9.1f %7.2f %9.2f | %8.3f %8.2f %8.2f %8.2f | %8.2f %7.2f %6.1f %5.1f%% %5.1f%% %016llx\n",
      r.scenario.c_str(), r.robots, r.threads, r.ticks, r.world_ticks_per_s(), r.real_time_factor(), r.mean.step,
      r.mean.commands, r.mean.physics, r.mean.sensing, r.mean.media, r.step_cpu_ms, r.driver_ms,
      r.rab_packets_per_robot, 100 * r.rab_occluded_fraction, 100 * r.steal_fraction,
      static_cast<unsigned long long>(r.state_hash));
  std::fflush(stdout);
}

void write_csv(const std::string& path, const std::vector<Row>& rows) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "scenario,robots,threads,build_type,ticks_per_second,physics_iterations,warmup_ticks,ticks,ticks_per_s,"
         "real_time_factor,step_ms,commands_ms,physics_ms,sensing_ms,media_ms,max_step_ms,step_cpu_ms,driver_ms,"
         "rab_packets_per_robot,rab_occluded_fraction,robot_collisions,state_hash,load_s,construct_s,"
         "steal_fraction\n";
  for (const Row& r : rows) {
    out << r.scenario << ',' << r.robots << ',' << r.threads << ',' << SWARM_BUILD_TYPE << ',' << r.ticks_per_second
        << ',' << r.physics_iterations << ',' << r.warmup << ',' << r.ticks << ',' << r.world_ticks_per_s() << ','
        << r.real_time_factor() << ',' << r.mean.step << ',' << r.mean.commands << ',' << r.mean.physics << ','
        << r.mean.sensing << ',' << r.mean.media << ',' << r.max_step_ms << ',' << r.step_cpu_ms << ','
        << r.driver_ms << ','
        << r.rab_packets_per_robot << ',' << r.rab_occluded_fraction << ',' << r.robot_collisions << ','
        << hex(r.state_hash) << ',' << r.load_s << ',' << r.construct_s << ',' << r.steal_fraction << '\n';
  }
}

// What the numbers were measured on: the CPU model (/proc/cpuinfo), logical CPUs, the kernel, the date (UTC).
nlohmann::json machine() {
  std::string cpu = "unknown";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  utsname system{};
  const std::string kernel = uname(&system) == 0 ? std::string(system.sysname) + " " + system.release : "unknown";
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return {{"cpu", cpu}, {"logical_cpus", std::thread::hardware_concurrency()}, {"kernel", kernel}, {"date", date}};
}

void write_json(const std::string& path, const std::vector<Row>& rows) {
  nlohmann::json runs = nlohmann::json::array();
  for (const Row& r : rows) {
    runs.push_back({{"scenario", r.scenario},
                    {"robots", r.robots},
                    {"threads", r.threads},
                    {"build_type", SWARM_BUILD_TYPE},
                    {"ticks_per_second", r.ticks_per_second},
                    {"physics_iterations", r.physics_iterations},
                    {"warmup_ticks", r.warmup},
                    {"ticks", r.ticks},
                    {"ticks_per_s", r.world_ticks_per_s()},
                    {"real_time_factor", r.real_time_factor()},
                    {"profile_ms",
                     {{"step", r.mean.step},
                      {"commands", r.mean.commands},
                      {"physics", r.mean.physics},
                      {"sensing", r.mean.sensing},
                      {"media", r.mean.media},
                      {"max_step", r.max_step_ms},
                      {"step_cpu", r.step_cpu_ms}}},
                    {"driver_ms", r.driver_ms},
                    {"rab_packets_per_robot", r.rab_packets_per_robot},
                    {"rab_occluded_fraction", r.rab_occluded_fraction},
                    {"robot_collisions", r.robot_collisions},
                    {"state_hash", hex(r.state_hash)},
                    {"load_s", r.load_s},
                    {"construct_s", r.construct_s},
                    {"steal_fraction", r.steal_fraction}});
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << nlohmann::json{{"benchmark", "world"}, {"machine", machine()}, {"runs", runs}}.dump(2) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"bench_world: ticks per second of the world alone (no DDS, no agents) on footbot_diffusion "
               "scenarios, with the per-stage profile"};
  app.add_option("scenarios", options.scenarios, "scenario files")
      ->default_val(std::vector<std::string>{SWARM_SOURCE_DIR "/experiments/diffusion_100.argos",
                                             SWARM_SOURCE_DIR "/experiments/diffusion_1000.argos",
                                             SWARM_SOURCE_DIR "/experiments/diffusion_10000.argos"});
  // The last occurrence of an option counts, so bench/run's defaults can be overridden on its command line.
  app.add_option("--ticks", options.ticks, "measured ticks per run (fewer if --max-seconds runs out first)")
      ->check(CLI::Range(1, 1000000))
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--warmup", options.warmup, "ticks stepped before measuring")
      ->check(CLI::Range(0, 1000000))
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--max-seconds", options.max_seconds, "wall-time budget of the measured ticks of a run")
      ->check(CLI::PositiveNumber)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--threads", options.threads,
                 "world thread counts, each scenario runs with each (results are identical for any count)")
      ->delimiter(',')
      ->check(CLI::Range(1, 64));
  app.add_option("--csv", options.csv, "write the rows as CSV");
  app.add_option("--json", options.json, "write the rows as JSON");
  CLI11_PARSE(app, argc, argv);

  std::printf("bench_world: %s build, up to %d measured ticks after %d warm-up ticks (at most %.0f s per run)\n",
              SWARM_BUILD_TYPE, options.ticks, options.warmup, options.max_seconds);
  print_header();
  std::vector<Row> rows;
  try {
    for (const std::string& path : options.scenarios) {
      for (const int threads : options.threads) {
        rows.push_back(run_scenario(path, threads, options));
        print_row(rows.back());
      }
    }
    if (!options.csv.empty()) write_csv(options.csv, rows);
    if (!options.json.empty()) write_json(options.json, rows);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "bench_world: %s\n", error.what());
    return 2;
  }
  std::printf("ticks/s and RTF count the world's step() only (commands + physics + sensing + media, wall clock, "
              "means over the measured ticks); cpu ms is the process CPU time of a step (above the step ms with "
              "threads, below it when the machine was busy); driver is the in-process footbot_diffusion "
              "controller, outside the world; steal is the share of the machine's CPU time the hypervisor gave "
              "to other guests during the measured ticks (a noisy host also slows a run without it).\n");
  return 0;
}
