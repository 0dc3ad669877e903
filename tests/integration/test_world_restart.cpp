// The agent side of a world that goes away (issue: "a restarted world does not need the agents restarted"): the
// world and the eight thesis agents are started by hand, as a hardware set-up or a user would; the world is
// killed with SIGKILL mid-run; the agents stay up and answer nothing (their commands stop with the readings);
// a new world on the same domain starts from tick 0 and runs to completion with the same agent processes. Once
// as a set-up by hand without a run token (each agent attaches to the first world it hears, and to the next once
// that one is silent), once with one (the replacement world announces the same token as the first).
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>

#include <nlohmann/json.hpp>

#include "idl/shm_cleanup.hpp"
#include "orchestrator/process.hpp"
#include "orchestrator/run.hpp"
#include "scenario/scenario.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

std::vector<std::string> world_argv(const std::string& out, int domain, const char* duration,
                                    const std::string& run_token) {
  std::vector<std::string> argv = {bin("swarm_world"), "--scenario", source("experiments/thesis.argos"), "--out", out,
                                   "--mode", "realtime", "--duration", duration, "--domain", std::to_string(domain),
                                   "--startup-timeout", "60"};
  if (!run_token.empty()) argv.insert(argv.end(), {"--run-token", run_token});
  return argv;
}

void agents_outlive_a_killed_world_and_drive_its_replacement(const std::string& name, int domain,
                                                              const std::string& run_token) {
  // On the default transport (UDPv4 only, no shared memory): a SIGKILL of the world can no longer leave a lock
  // that an agent's Fast DDS thread times out on (docs/robustness.md, "the world is SIGKILLed").
  const std::string out = fresh_dir(name);
  const auto shm_before = shm_files();
  const scenario::Scenario thesis = scenario::load_scenario(source("experiments/thesis.argos"));
  orchestrator::ProcessGroup processes;
  StatusProbe probe(domain);

  const std::size_t first = processes.start("world", world_argv(out + "/first", domain, "600", run_token), out + "/world1.log");
  std::vector<std::size_t> agents;
  for (const auto& robot : thesis.robots) {
    agents.push_back(processes.start(robot.id, orchestrator::agent_argv(thesis, robot, SWARM_BIN_DIR, domain, run_token),
                                     out + "/" + robot.id + ".log"));
  }
  ASSERT_TRUE(probe.wait_for_tick(20, std::chrono::seconds(120))) << read_file(out + "/world1.log");
  const pid_t first_pid = processes.child(first).pid;
  processes.signal(first, SIGKILL);
  ASSERT_TRUE(processes.wait(first, std::chrono::seconds(10)));
  // Fast DDS cannot clean up after a SIGKILLed process; the orchestrator would do this.
  wire::clean_stale_shm({first_pid});
  wire::remove_orphan_ports();
  for (std::size_t a : agents) EXPECT_TRUE(processes.child(a).running()) << processes.child(a).name;
  // Every agent notices the silence (its --world-timeout, 2 s) before the next world comes.
  const auto noticed = [&] {
    for (std::size_t a : agents) {
      if (read_file(out + "/" + processes.child(a).name + ".log").find("waiting for the world to come back") ==
          std::string::npos) {
        return false;
      }
    }
    return true;
  };
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!noticed() && std::chrono::steady_clock::now() < give_up) ::poll(nullptr, 0, 50);
  ASSERT_TRUE(noticed()) << "not every agent reported the world lost";

  // A new world, same domain: tick 0 again, and the same agents answer it to the end.
  const std::size_t second = processes.start("world", world_argv(out + "/second", domain, "5", run_token), out + "/world2.log");
  ASSERT_TRUE(processes.wait(second, std::chrono::seconds(120))) << read_file(out + "/world2.log");
  const orchestrator::ChildExit exit = *processes.child(second).exit;
  EXPECT_FALSE(exit.signaled);
  EXPECT_EQ(exit.code, 0) << read_file(out + "/world2.log");
  const auto result = nlohmann::json::parse(read_file(out + "/second/world_result.json"));
  EXPECT_TRUE(result["completed"].get<bool>());
  EXPECT_EQ(result["ticks"], 50);
  for (const auto& robot : result["robots"]) {
    EXPECT_TRUE(robot["alive"].get<bool>()) << robot["id"];
    EXPECT_GE(robot["commands_received"].get<int>(), 45) << robot["id"];  // realtime: a few may be late
  }
  std::vector<pid_t> pids = {first_pid, processes.child(second).pid};
  for (std::size_t a : agents) {
    EXPECT_TRUE(processes.child(a).running()) << processes.child(a).name << " did not outlive the worlds";
    pids.push_back(processes.child(a).pid);
    // Each agent saw the world go quiet and come back, and was never restarted.
    const std::string log = read_file(out + "/" + processes.child(a).name + ".log");
    EXPECT_NE(log.find("the world restarted"), std::string::npos) << log;
    // Attached to the first world's writer, then to the replacement's; the killed world never spoke again.
    EXPECT_EQ(count_of(log, "taking readings from writer"), 2u) << log;
    EXPECT_EQ(log.find("ignoring readings"), std::string::npos) << log;
  }
  processes.stop_all(std::chrono::milliseconds(5000));
  for (std::size_t a : agents) {
    ASSERT_TRUE(processes.child(a).exit.has_value());
    EXPECT_FALSE(processes.child(a).exit->signaled) << processes.child(a).name << " did not stop on SIGTERM";
  }
  // As the orchestrator does at the end of a run: the killed world's ports are orphans once everyone left them.
  wire::clean_stale_shm({first_pid});
  wire::remove_orphan_ports();
  for (const auto& f : stale_shm(shm_before, pids)) ADD_FAILURE() << "stale /dev/shm/" << f;
}

TEST(WorldRestart, AgentsOutliveAKilledWorldAndDriveItsReplacement) {
  agents_outlive_a_killed_world_and_drive_its_replacement("world_restart", test_domain(37), "");
}

TEST(WorldRestart, WithARunTokenTheReplacementAnnouncingItIsDriven) {
  agents_outlive_a_killed_world_and_drive_its_replacement("world_restart_token", test_domain(39),
                                                          orchestrator::new_run_token());
}

}  // namespace
}  // namespace swarm::testing
