// Whose readings an agent takes (docs/wire.md): a stray participant on the run's domain publishes bogus readings
// on rt/fb0/sensors throughout a lockstep run of the thesis experiment, one right after each of the world's own
// (ticks far in the future, an absurd pose, and an owner that is not fb0's agent). An agent that answered them
// would write commands the world rejects as future_tick, and would take the bogus owner for a live rival and exit.
// fb0's agent must ignore them all and count them; the run must be the seed's own run, bit for bit: its first
// 60 s of poses.csv hash to the golden ones of test_golden_trajectory. The run is ten times that long, so that
// the stray, which joins before the run and is discovered with the agents, writes during most of it however
// long discovery takes on a busy host (lockstep runs the 600 golden ticks in under a second).
#include <gtest/gtest.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "idl/participant.hpp"
#include "idl/qos.hpp"
#include "idl/topics.hpp"
#include "../scoped_env.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

namespace dds = eprosima::fastdds::dds;

constexpr std::uint32_t kBogusTicks = 1000000000;  // every bogus reading's tick is above this

// FNV-1a 64 of poses.csv, as test_golden_trajectory.cpp computes it for the golden file.
std::string fnv1a_64_hex(const std::string& bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  char buffer[19];
  std::snprintf(buffer, sizeof(buffer), "0x%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

// The golden file's "fnv1a64 0x..." and "bytes N" (the poses.csv of the thesis' own 60 s).
struct Golden {
  std::string hash;
  std::size_t bytes = 0;
};

Golden read_golden() {
  std::istringstream in(read_file(source("tests/integration/golden/thesis_lockstep_poses.txt")));
  Golden golden;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string key, value;
    fields >> key >> value;
    if (key == "fnv1a64") golden.hash = value;
    if (key == "bytes") golden.bytes = std::stoul(value);
  }
  return golden;
}

// A participant that is not the run's world, on its domain: for every reading the world writes to fb0, it writes
// a bogus one of its own. It joins before the run starts, so it is there from fb0's first reading on.
class StrayReadings : private dds::DataWriterListener {
 public:
  explicit StrayReadings(int domain)
      : participant_(wire::ParticipantOptions{domain, "stray_readings", true}),
        reader_(participant_, wire::sensors_topic("fb0"), wire::sensors_reader_qos(),
                [this](const msg::FootBotSensors& real) { answer(real); }) {
    dds::DataWriterQos qos = wire::sensors_writer_qos();
    qos.data_sharing().off();  // the test owns no /dev/shm segment
    writer_ = participant_.create_writer(participant_.topic<msg::FootBotSensorsPubSubType>(wire::sensors_topic("fb0")),
                                         qos, this);
  }
  ~StrayReadings() override { participant_.delete_writer(writer_); }
  StrayReadings(const StrayReadings&) = delete;
  StrayReadings& operator=(const StrayReadings&) = delete;

  // Bogus readings written while the stray's writer had matched fb0's agent's reader (besides its own), and the
  // world's tick the first of them followed.
  std::uint64_t delivered() const { return delivered_.load(); }
  std::uint32_t first_tick() const { return first_tick_.load(); }

 private:
  void answer(const msg::FootBotSensors& real) {
    if (real.tick() >= kBogusTicks) return;  // its own, seen through its own reader
    msg::FootBotSensors bogus = real;
    bogus.tick(kBogusTicks + real.tick());
    bogus.time(1e6 + real.time());
    bogus.x(1e6);
    bogus.y(-1e6);
    bogus.yaw(3.0);
    // A rival owner whose tick advances: an agent that believed it would exit as the duplicate.
    std::array<std::uint8_t, 12> rival{};
    rival.fill(0xab);
    bogus.owner().participant(rival);
    bogus.owner().pid(1);
    bogus.owner().tick(real.tick());
    // Read before the write: a synchronous write delivers to this participant's own reader at once, in this
    // thread, into the buffer `real` refers to.
    const std::uint32_t tick = real.tick();
    if (writer_->write(&bogus) && matched_.load() > 1 && delivered_++ == 0) first_tick_ = tick;
  }
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& status) override {
    matched_ = status.current_count;
  }

  wire::Participant participant_;
  dds::DataWriter* writer_ = nullptr;
  std::atomic<int> matched_{0};
  std::atomic<std::uint64_t> delivered_{0};
  std::atomic<std::uint32_t> first_tick_{0};
  wire::Reader<msg::FootBotSensors, msg::FootBotSensorsPubSubType> reader_;  // last: it calls answer()
};

void expect_fb0_ignored_the_stray(const std::string& out, const CliResult& result, std::uint64_t delivered,
                                  std::uint32_t first_tick) {
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_EQ(summary["ticks"], 6000);
  const auto processes = expect_clean_exits(summary);  // fb0's agent did not exit as a duplicate
  EXPECT_EQ(processes.size(), 9u + (summary["discovery"] == "server" ? 1u : 0u));
  for (const auto& robot : summary["robots"]) {
    const std::string id = robot["id"].get<std::string>();
    EXPECT_EQ(robot["commands_rejected"], 0) << id << " answered readings that were not its world's: "
                                             << robot["commands_rejected_by"];
    if (id != "fb0") {
      EXPECT_EQ(robot["readings_ignored"], 0) << id;
    }
  }
  const nlohmann::json& fb0 = robot_entry(summary, "fb0");
  ASSERT_TRUE(fb0.is_object()) << summary.dump(2);
  EXPECT_EQ(fb0["commands_rejected_by"]["future_tick"], 0);
  ASSERT_TRUE(fb0["readings_ignored"].is_number()) << fb0;
  EXPECT_GT(delivered, 0u) << "the stray never reached fb0's agent";
  std::cout << "the stray wrote " << delivered << " bogus readings to fb0's agent, from tick " << first_tick << "\n";
  EXPECT_GT(fb0["readings_ignored"].get<std::uint64_t>(), 0u) << fb0;
  EXPECT_EQ(fb0["readings_ignored_by"]["wrong_token"], fb0["readings_ignored"]) << fb0;
  // One warning for the one stray writer, with the reason; and the count in the agent's last line.
  const std::string log = read_file(out + "/logs/fb0.log");
  EXPECT_NE(log.find("[warning] fb0: ignoring readings from writer "), std::string::npos) << log;
  EXPECT_NE(log.find("does not announce this run's token"), std::string::npos) << log;
  EXPECT_NE(log.find("ignored " + std::to_string(fb0["readings_ignored"].get<std::uint64_t>()) + " ("),
            std::string::npos)
      << log;
  // fb0 went exactly where it goes without the stray: the first 60 s are the golden ones, byte for byte.
  ASSERT_EQ(summary["messages"]["missed_commands"], 0) << "the run was not its seed's deterministic run";
  const Golden golden = read_golden();
  const std::string poses = read_file(out + "/poses.csv");
  ASSERT_GT(poses.size(), golden.bytes);
  EXPECT_EQ(poses[golden.bytes - 1], '\n');
  EXPECT_EQ(fnv1a_64_hex(poses.substr(0, golden.bytes)), golden.hash) << out << "/poses.csv";
}

void run_with_stray(const std::string& name, int domain, const std::string& discovery) {
  const std::string out = fresh_dir(name);
  const auto shm_before = shm_files();
  // Under --discovery server, the stray is a client of the run's server too (its port: run.cpp), and learns
  // the world through it; clients retry until the server answers.
  std::optional<ScopedEnv> server;
  if (discovery == "server") server.emplace("ROS_DISCOVERY_SERVER", ("127.0.0.1:" + std::to_string(11811 + domain)).c_str());
  std::uint64_t delivered = 0;
  std::uint32_t first_tick = 0;
  CliResult result;
  {
    StrayReadings stray(domain);
    server.reset();  // the run sets it for its own processes
    result = run_swarm({"run", source("experiments/thesis.argos"), "--out", out, "--seed", "124", "--mode", "lockstep",
                        "--duration", "600", "--quiet", "--discovery", discovery, "--domain", std::to_string(domain)},
                       out + "/swarm.log");
    delivered = stray.delivered();
    first_tick = stray.first_tick();
  }
  expect_fb0_ignored_the_stray(out, result, delivered, first_tick);
  for (const auto& f : stale_shm(shm_before, process_pids(read_file(out + "/summary.json")))) {
    ADD_FAILURE() << "stale /dev/shm/" << f;
  }
}

TEST(StrayReadings, AgentIgnoresReadingsFromAParticipantThatIsNotItsWorld) {
  run_with_stray("stray_readings", test_domain(41), "simple");
}

// The token travels in the world's participant announcement, which a discovery server relays to the clients
// that share a topic with it (the default above 16 robots).
TEST(StrayReadings, AgentIgnoresTheStrayBehindADiscoveryServerToo) {
  run_with_stray("stray_readings_server", test_domain(43), "server");
}

}  // namespace
}  // namespace swarm::testing
