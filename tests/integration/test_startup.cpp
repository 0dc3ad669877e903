// `swarm run`'s start-up never hangs and refuses what cannot work: a process that exits before tick 0 ends the
// run at once, naming it and its last log line; the launch deadline names the robots that never connected; a
// DDS domain another run holds is refused. Stand-in agents and worlds are small scripts in a --bin-dir of the
// test's own, beside links to the real binaries. Nothing may be left in the process table or in /dev/shm.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "orchestrator/domain_lock.hpp"
#include "../scoped_env.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A --bin-dir: `agent` and `world` are shell scripts, or "" for a link to the real binary.
std::string bin_dir(const std::string& name, const std::string& agent, const std::string& world = "") {
  const std::string dir = fresh_dir("startup_bin_" + name);
  for (const auto& [exe, script] : {std::pair<std::string, std::string>{"swarm_agent", agent}, {"swarm_world", world}}) {
    const std::string path = dir + "/" + exe;
    if (script.empty()) {
      fs::create_symlink(bin(exe), path);
    } else {
      std::ofstream(path) << "#!/bin/sh\n" << script << "\n";
      fs::permissions(path, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
    }
  }
  return dir;
}

// A stand-in agent that is the real one for the robots `real` matches (a shell case pattern of ids) and does
// `otherwise` for the others.
std::string agent_script(const std::string& real, const std::string& otherwise) {
  return "id=$(echo \" $* \" | sed 's/.* --id \\([^ ]*\\) .*/\\1/')\n"
         "case \"$id\" in " + real + ") exec " + bin("swarm_agent") + " \"$@\";; esac\n" + otherwise;
}

// Processes whose command line has `--domain <domain>`: what a run in that domain started.
std::vector<pid_t> processes_in_domain(int domain) {
  std::vector<pid_t> out;
  const std::string needle = std::string("--domain\0", 9) + std::to_string(domain) + std::string("\0", 1);
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (read_file(entry.path().string() + "/cmdline").find(needle) != std::string::npos) {
      out.push_back(std::stoi(name));
    }
  }
  return out;
}

// The last line of the run's output.
std::string last_line(const std::string& output) {
  std::string text = output;
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text.substr(text.find_last_of('\n') == std::string::npos ? 0 : text.find_last_of('\n') + 1);
}

struct StartupRun {
  CliResult result;
  double seconds = 0;
};

// `swarm run` of `scenario` with the stand-ins of `bins`, in `domain`; afterwards nothing of it is left.
StartupRun run_startup(const std::string& name, const std::string& scenario, const std::string& bins, int domain,
                const std::vector<std::string>& extra) {
  const std::string out = fresh_dir("startup_" + name);
  const auto shm_before = shm_files();
  std::vector<std::string> args = {"run", scenario, "--out", out + "/run", "--duration", "5", "--quiet",
                                   "--bin-dir", bins, "--domain", std::to_string(domain)};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto start = Clock::now();
  StartupRun run;
  run.result = run_swarm(args, out + "/swarm.log", std::chrono::seconds(120));
  run.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(processes_in_domain(domain), std::vector<pid_t>{}) << name << ": processes left behind";
  EXPECT_EQ(stale_shm(shm_before, {}), std::vector<std::string>{}) << name;
  return run;
}

std::string thesis() { return source("experiments/thesis.argos"); }

TEST(Startup, AgentThatExitsEndsTheStartUpAtOnce) {
  const int domain = test_domain(1);
  const std::string bins =
      bin_dir("exit", agent_script("fb0|fb1|fb3|eb*", "echo \"robot id 'fb2': a constraint this agent found\"\nexit 3"));
  // A deadline the test would time out on first: what ends the run is the exit.
  const StartupRun run = run_startup("exit", thesis(), bins, domain, {"--launch-timeout", "600"});
  EXPECT_EQ(run.result.exit_code, 1) << run.result.output;
  EXPECT_EQ(last_line(run.result.output),
            "swarm: error: robot fb2's agent exited with code 3 before the run started: \"robot id 'fb2': a "
            "constraint this agent found\" (" + fs::temp_directory_path().string() + "/swarm_it_startup_exit_" +
                std::to_string(::getpid()) + "/run/logs/fb2.log)")
      << run.result.output;
  EXPECT_LT(run.seconds, 60) << run.result.output;
  EXPECT_FALSE(fs::exists(fs::temp_directory_path() / ("swarm_it_startup_exit_" + std::to_string(::getpid())) /
                          "run/summary.json"));
}

TEST(Startup, AgentKilledBySignalIsNamedWithTheSignal) {
  const int domain = test_domain(2);
  const std::string bins = bin_dir("signal", agent_script("fb*|eb0|eb1|eb3", "echo 'eb2 about to crash'\nkill -9 $$"));
  const StartupRun run = run_startup("signal", thesis(), bins, domain, {"--launch-timeout", "600"});
  EXPECT_EQ(run.result.exit_code, 1) << run.result.output;
  EXPECT_NE(last_line(run.result.output)
                .find("swarm: error: robot eb2's agent was killed by signal 9 (Killed) before the run started: \"eb2 "
                      "about to crash\""),
            std::string::npos)
      << run.result.output;
  EXPECT_LT(run.seconds, 60) << run.result.output;
}

TEST(Startup, WorldThatExitsIsNamed) {
  const int domain = test_domain(3);
  const std::string bins = bin_dir("world", "exec sleep 1000", "echo 'world: no such scenario feature'\nexit 5");
  const StartupRun run = run_startup("world", thesis(), bins, domain, {"--launch-timeout", "600"});
  EXPECT_EQ(run.result.exit_code, 1) << run.result.output;
  EXPECT_NE(last_line(run.result.output)
                .find("swarm: error: the world exited with code 5 before the run started: \"world: no such "
                      "scenario feature\""),
            std::string::npos)
      << run.result.output;
  EXPECT_LT(run.seconds, 60) << run.result.output;
}

// fb0's agent is real, the others never start their DDS participant: the deadline names exactly those.
TEST(Startup, LaunchDeadlineNamesTheRobotsThatNeverConnected) {
  const int domain = test_domain(4);
  const std::string bins = bin_dir("deadline", agent_script("fb0", "exec sleep 1000"));
  const StartupRun run = run_startup("deadline", thesis(), bins, domain, {"--launch-timeout", "10"});
  EXPECT_EQ(run.result.exit_code, 1) << run.result.output;
  EXPECT_EQ(last_line(run.result.output),
            "swarm: error: the run did not start within 10 s (--launch-timeout): 7 of 8 agents never connected: "
            "fb1, fb2, fb3, eb0, eb1, eb2, eb3")
      << run.result.output;
  EXPECT_LT(run.seconds, 60) << run.result.output;
}

// Beyond 20 robots the line names the first 20 and counts the rest.
TEST(Startup, LaunchDeadlineCountsBeyondTwentyRobots) {
  const std::string path = fresh_dir("startup_many_scenario") + "/many.argos";
  write_line_scenario(path, 25, 12);
  const int domain = test_domain(5);
  const std::string bins = bin_dir("many", "exec sleep 1000");
  const StartupRun run = run_startup("many", path, bins, domain, {"--launch-timeout", "5", "--discovery", "simple"});
  EXPECT_EQ(run.result.exit_code, 1) << run.result.output;
  EXPECT_EQ(last_line(run.result.output),
            "swarm: error: the run did not start within 5 s (--launch-timeout): 25 of 25 agents never connected: "
            "fb0, fb1, fb2, fb3, fb4, fb5, fb6, fb7, fb8, fb9, fb10, fb11, fb12, fb13, fb14, fb15, fb16, fb17, "
            "fb18, fb19 and 5 more")
      << run.result.output;
}

// A domain another run holds is refused before anything starts, whether --domain or SWARM_DOMAIN gave it.
TEST(Startup, TakenDomainIsRefused) {
  const int domain = test_domain(6);
  const orchestrator::DomainLock held = orchestrator::DomainLock::exactly(orchestrator::kDomainLockDir, domain);
  const std::string taken = "DDS domain " + std::to_string(domain) + " is taken by another run on this host (pid " +
                            std::to_string(::getpid()) + ", lock " +
                            orchestrator::domain_lock_path(orchestrator::kDomainLockDir, domain) +
                            "); give another, or none for a free one\n";
  const std::string out = fresh_dir("startup_taken");
  CliResult r = run_swarm({"run", thesis(), "--out", out + "/run", "--domain", std::to_string(domain)},
                          out + "/swarm.log", std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "swarm: error: --domain " + std::to_string(domain) + ": " + taken);
  {
    const ScopedEnv env("SWARM_DOMAIN", std::to_string(domain).c_str());
    r = run_swarm({"run", thesis(), "--out", out + "/run"}, out + "/swarm.log", std::chrono::seconds(60));
  }
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "swarm: error: SWARM_DOMAIN " + std::to_string(domain) + ": " + taken);
  {
    const ScopedEnv env("SWARM_DOMAIN", "forty-two");
    r = run_swarm({"run", thesis(), "--out", out + "/run"}, out + "/swarm.log", std::chrono::seconds(60));
  }
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "swarm: error: SWARM_DOMAIN 'forty-two' is not a DDS domain id (0..232)\n");
  EXPECT_FALSE(fs::exists(out + "/run/logs/world.log"));
}

}  // namespace
}  // namespace swarm::testing
