// `swarm run --transport udp`: no process of the run maps any shared memory (no Fast DDS shared-memory
// transport, no data-sharing), so an agent frozen for longer than Fast DDS's 1 s interprocess lock timeout
// cannot abort the world (docs/robustness.md, "A frozen agent and shared memory"). The run still completes,
// with the frozen agent marked dead and back.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

// The /dev/shm files process `pid` has mapped (its memory map names them).
std::vector<std::string> shm_mappings(pid_t pid) {
  std::vector<std::string> out;
  std::ifstream maps("/proc/" + std::to_string(pid) + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto at = line.find("/dev/shm/");
    if (at != std::string::npos) out.push_back(line.substr(at));
  }
  return out;
}

TEST(UdpTransport, NoProcessMapsSharedMemoryAndAFrozenAgentDoesNotStopTheWorld) {
  const std::string out = fresh_dir("udp");
  const auto shm_before = shm_files();
  const int domain = test_domain(31);
  StatusProbe probe(domain);
  SwarmCli cli({"run", source("experiments/thesis.argos"), "--out", out, "--mode", "realtime", "--duration", "12",
                "--transport", "udp", "--domain", std::to_string(domain), "--quiet"},
               out + "/swarm.log");
  ASSERT_TRUE(probe.wait_for_tick(10, std::chrono::seconds(120))) << read_file(out + "/swarm.log");
  const auto worlds = children_named(cli.pid(), "swarm_world");
  const auto agents = children_named(cli.pid(), "swarm_agent");
  ASSERT_EQ(worlds.size(), 1u);
  ASSERT_EQ(agents.size(), 8u);
  for (pid_t pid : concat(worlds, agents)) {
    const auto mapped = shm_mappings(pid);
    EXPECT_TRUE(mapped.empty()) << "pid " << pid << " maps " << mapped.front();
  }

  // Freeze fb1's agent for 2.5 s, longer than any Fast DDS interprocess lock timeout, then let it go.
  const pid_t fb1 = agent_pid(cli.pid(), "fb1");
  ASSERT_GT(fb1, 0);
  ASSERT_EQ(::kill(fb1, SIGSTOP), 0);
  const std::uint32_t frozen_at = probe.tick();
  ASSERT_TRUE(probe.wait_for_tick(frozen_at + 25, std::chrono::seconds(30)));  // 2.5 s of realtime ticks
  ASSERT_EQ(::kill(fb1, SIGCONT), 0);

  const CliResult result = cli.finish(std::chrono::seconds(120));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_EQ(summary["transport"], "udp");
  EXPECT_TRUE(robot_entry(summary, "fb1")["alive"].get<bool>()) << "fb1 did not come back after SIGCONT";
  bool marked_dead = false;
  for (const auto& e : summary["faults"]["observed"]) {
    if (e["robot"] == "fb1" && e["event"] == "dead") marked_dead = true;
  }
  EXPECT_TRUE(marked_dead) << summary["faults"]["observed"].dump();
  for (pid_t pid : concat(worlds, agents)) EXPECT_FALSE(process_exists(pid)) << pid;
  for (const auto& f : stale_shm(shm_before, concat(worlds, agents))) ADD_FAILURE() << "stale /dev/shm/" << f;
}

}  // namespace
}  // namespace swarm::testing
