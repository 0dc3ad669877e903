// The lines a failed start-up ends with (startup.hpp): who exited, how, and its last log line; the launch
// deadline's robots that never connected, from the world's start-up status. No processes, no DDS.
#include "orchestrator/startup.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace swarm::orchestrator {
namespace {

namespace msg = swarm_msgs::msg;

std::string scratch_log(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("swarm_test_startup_" + name + "_" + std::to_string(::getpid()) + ".log"))
                               .string();
  std::ofstream(path) << text;
  return path;
}

std::vector<std::string> ids(const std::string& prefix, int n) {
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

TEST(StartupMessages, LastLogLineIsTheLastNonBlankOne) {
  EXPECT_EQ(last_log_line(scratch_log("last", "first\n[12:00:00.000] [agent fb3] [error] second  \n\n  \n")),
            "[12:00:00.000] [agent fb3] [error] second");
  EXPECT_EQ(last_log_line(scratch_log("none", "")), "");
  EXPECT_EQ(last_log_line("/nonexistent/fb0.log"), "");
  EXPECT_EQ(last_log_line(scratch_log("long", std::string(400, 'x'))), std::string(300, 'x') + "...");
}

TEST(StartupMessages, ExitNamesTheProcessHowAndItsLastLine) {
  const std::string log = scratch_log("exit", "robot id 'fb300': index 300 does not fit\n");
  EXPECT_EQ(exit_before_start("fb300", ChildExit{false, 2}, log),
            "robot fb300's agent exited with code 2 before the run started: \"robot id 'fb300': index 300 does not "
            "fit\" (" + log + ")");
  EXPECT_EQ(exit_before_start("world", ChildExit{true, SIGSEGV}, scratch_log("world", "")),
            "the world was killed by signal 11 (Segmentation fault) before the run started, with an empty log (" +
                scratch_log("world", "") + ")");
  EXPECT_EQ(exit_before_start("discovery", ChildExit{false, 1}, log).rfind("the discovery server exited with code 1", 0),
            0u);
}

TEST(StartupMessages, NamesAllRobotsUpToTwentyThenCounts) {
  EXPECT_EQ(name_robots({"fb0", "eb1"}), "fb0, eb1");
  EXPECT_EQ(name_robots(ids("fb", 20)), "fb0, fb1, fb2, fb3, fb4, fb5, fb6, fb7, fb8, fb9, fb10, fb11, fb12, fb13, "
                                        "fb14, fb15, fb16, fb17, fb18, fb19");
  EXPECT_EQ(name_robots(ids("fb", 21)), name_robots(ids("fb", 20)) + " and 1 more");
  EXPECT_EQ(name_robots(ids("fb", 1000)), name_robots(ids("fb", 20)) + " and 980 more");
}

msg::WorldStatus startup_status(const std::vector<std::string>& robots, const std::vector<bool>& connected) {
  msg::WorldStatus status;
  status.robots(static_cast<std::uint32_t>(robots.size()));
  std::uint32_t alive = 0;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    msg::RobotStatus r;
    r.robot(robots[i]);
    r.alive(connected[i]);
    alive += connected[i] ? 1 : 0;
    status.robot_status().push_back(r);
  }
  status.alive(alive);
  return status;
}

TEST(StartupMessages, DeadlineNamesTheRobotsThatNeverConnected) {
  const std::vector<std::string> robots = {"fb0", "fb1", "eb0", "eb1"};
  const msg::WorldStatus some = startup_status(robots, {true, false, true, false});
  EXPECT_EQ(launch_deadline_message(30.4, robots, &some, "out"),
            "the run did not start within 30.4 s (--launch-timeout): 2 of 4 agents never connected: fb1, eb1");
  const msg::WorldStatus all = startup_status(robots, {true, true, true, true});
  EXPECT_EQ(launch_deadline_message(30.4, robots, &all, "out"),
            "the run did not start within 30.4 s (--launch-timeout): every agent connected, but not every one "
            "answered tick 0 (out/logs/world.log)");
  EXPECT_EQ(launch_deadline_message(5, robots, nullptr, "out"),
            "the run did not start within 5 s (--launch-timeout): the world reported no start-up progress, so no "
            "agent is known to have connected: fb0, fb1, eb0, eb1 (out/logs/world.log)");
}

TEST(StartupMessages, DeadlineCountsBeyondTwenty) {
  const std::vector<std::string> robots = ids("fb", 1000);
  std::vector<bool> connected(1000, false);
  for (int i = 0; i < 255; ++i) connected[i] = true;
  const msg::WorldStatus status = startup_status(robots, connected);
  const std::string line = launch_deadline_message(130, robots, &status, "out");
  EXPECT_EQ(line.rfind("the run did not start within 130 s (--launch-timeout): 745 of 1000 agents never connected: "
                       "fb255, fb256, ",
                       0),
            0u)
      << line;
  const std::string tail = "fb273, fb274 and 725 more";
  EXPECT_EQ(line.substr(line.size() - tail.size()), tail) << line;
}

}  // namespace
}  // namespace swarm::orchestrator
