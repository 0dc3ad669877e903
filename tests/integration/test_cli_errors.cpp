// Bad input to `swarm run`: one clear line naming the problem, a non-zero exit, and no process started.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

// The thesis scenario with one substitution applied, written to a scratch file.
std::string thesis_with(const std::string& name, const std::string& from, const std::string& to) {
  std::string text = read_file(source("experiments/thesis.argos"));
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("thesis.argos has no '" + from + "'");
  text.replace(at, from.size(), to);
  const std::string path = fresh_dir("cli_" + name) + "/" + name + ".argos";
  std::ofstream(path) << text;
  return path;
}

struct BadCase {
  std::string name;
  std::string scenario;       // path
  std::string expected;       // substring of the error line
};

void expect_clean_refusal(const BadCase& c) {
  const std::string out = fresh_dir("cli_out_" + c.name);
  const CliResult r = run_swarm({"run", c.scenario, "--out", out + "/run", "--quiet"}, out + "/swarm.log",
                                std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
  // Exactly one line, saying what is wrong.
  ASSERT_FALSE(r.output.empty()) << c.name;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << c.name << ": " << r.output;
  EXPECT_EQ(r.output.rfind("swarm: error: ", 0), 0u) << c.name << ": " << r.output;
  EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.name << ": expected '" << c.expected << "' in "
                                                         << r.output;
  // Nothing was started.
  EXPECT_FALSE(std::filesystem::exists(out + "/run/logs/world.log")) << c.name;
}

TEST(CliErrors, MissingFile) {
  expect_clean_refusal({"missing", "/nonexistent/thesis.argos", "/nonexistent/thesis.argos"});
}

TEST(CliErrors, MalformedXml) {
  expect_clean_refusal({"malformed", thesis_with("malformed", "</arena>", "</arina>"), "malformed.argos"});
}

TEST(CliErrors, UnknownRobotKind) {
  expect_clean_refusal(
      {"kind", thesis_with("kind", "<eye-bot id=\"eb0\"", "<kilobot id=\"kb0\" /><eye-bot id=\"eb0\""),
       "unknown entity 'kilobot'"});
}

TEST(CliErrors, DuplicateRobotId) {
  expect_clean_refusal({"dup", thesis_with("dup", "<eye-bot id=\"eb1\"", "<eye-bot id=\"eb0\""), "eb0"});
}

TEST(CliErrors, NegativeParameter) {
  expect_clean_refusal({"negative", thesis_with("negative", "k=\"7\"", "k=\"-7\""), "'k'"});
}

TEST(CliErrors, NanParameter) {
  expect_clean_refusal({"nan", thesis_with("nan", "c=\"1\"", "c=\"nan\""), "'c'"});
}

TEST(CliErrors, NanScenarioNumber) {
  expect_clean_refusal({"nan_length", thesis_with("nan_length", "length=\"60\"", "length=\"nan\""), "length"});
}

// 300 foot-bots of the thesis' line controller: ids fb0..fb299, and the range-and-bearing protocol's one-byte
// index stops at 254 (rab_protocol.hpp). Refused up front, naming the first robot and how many more; before,
// the agents of fb255 on exited at start-up and the run waited for them.
TEST(CliErrors, RobotCountBeyondTheControllersIndex) {
  const std::string path = fresh_dir("cli_count") + "/count.argos";
  write_line_scenario(path, 300, 40);
  expect_clean_refusal({"count", path,
                        path + ": robot 'fb255': controller 'spring_damper_line' cannot drive it: index 255 does not "
                               "fit the one-byte range-and-bearing index (0..254) (and 44 more robots)"});
}

TEST(CliErrors, BadModeFlag) {
  const std::string out = fresh_dir("cli_mode");
  const CliResult r = run_swarm({"run", source("experiments/thesis.argos"), "--out", out + "/run", "--mode", "turbo"},
                                out + "/swarm.log", std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("turbo"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out + "/run/logs/world.log"));
}

// Not an error case, but the agent's half of the command line: `swarm_agent --list` names every controller a
// scenario may select, with the parameters that pick Table 3.1's sets (k 7 / c 1 or k 15 / c 1.5, lambda, d0).
TEST(AgentCli, ListsEveryControllerAndTheTable31Parameters) {
  const std::string out = fresh_dir("agent_list");
  orchestrator::ProcessGroup group;
  const std::size_t agent = group.start("swarm_agent", {bin("swarm_agent"), "--list"}, out + "/list.log");
  ASSERT_TRUE(group.wait(agent, std::chrono::seconds(30)));
  EXPECT_EQ(group.child(agent).exit->code, 0);
  EXPECT_FALSE(group.child(agent).exit->signaled);
  const std::string listing = "\n" + read_file(out + "/list.log");  // every entry starts a line
  for (const char* name : {"spring_damper_line (foot-bot)", "spring_damper_lattice (foot-bot)",
                           "spring_damper_circle (foot-bot)", "spring_damper_leader (foot-bot)",
                           "eye_bot_circle (eye-bot)", "aggregation (foot-bot)", "dispersion (foot-bot)",
                           "flocking (foot-bot)"}) {
    EXPECT_NE(listing.find(std::string("\n") + name), std::string::npos) << name << " not in:\n" << listing;
  }
  // The mesh controllers each take k, c, lambda and d0 (the leader's d0 with its default, 1).
  EXPECT_NE(listing.find("k = 7  [0, 1000]  spring stiffness k of eq. (14), N/m (Table 3.1: 7 or 15)"), std::string::npos);
  EXPECT_NE(listing.find("c = 1  [0, 1000]  damping coefficient c of eq. (14), N s/m (Table 3.1: 1 or 1.5)"),
            std::string::npos);
}

}  // namespace
}  // namespace swarm::testing
