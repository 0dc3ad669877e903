// Child supervision: exit codes, signals, stop_all's grace period and SIGKILL fallback, PR_SET_PDEATHSIG.
#include "orchestrator/process.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace swarm::orchestrator {
namespace {

std::string log_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("swarm_test_proc_" + name + ".log")).string();
}

TEST(ProcessGroup, ReportsExitCodeAndLogsOutput) {
  ProcessGroup group;
  const auto i = group.start("sh", {"/bin/sh", "-c", "echo hello; exit 3"}, log_path("exit"));
  ASSERT_TRUE(group.wait(i, std::chrono::seconds(10)));
  ASSERT_TRUE(group.child(i).exit.has_value());
  EXPECT_FALSE(group.child(i).exit->signaled);
  EXPECT_EQ(group.child(i).exit->code, 3);
  std::ifstream in(log_path("exit"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "hello");
  // An error exit may have left shared memory behind as much as a kill.
  ASSERT_EQ(group.unclean_exit_pids().size(), 1u);
  EXPECT_EQ(group.unclean_exit_pids()[0], group.child(i).pid);
}

TEST(ProcessGroup, OnlyAZeroExitCountsAsClean) {
  ProcessGroup group;
  const auto ok = group.start("ok", {"/bin/sh", "-c", "exit 0"}, log_path("ok"));
  const auto bad = group.start("bad", {"/bin/sh", "-c", "exit 1"}, log_path("bad"));
  ASSERT_TRUE(group.wait(ok, std::chrono::seconds(10)));
  ASSERT_TRUE(group.wait(bad, std::chrono::seconds(10)));
  EXPECT_EQ(group.unclean_exit_pids(), std::vector<pid_t>{group.child(bad).pid});
}

TEST(ProcessGroup, StopAllKillsWhatIgnoresSigterm) {
  ProcessGroup group;
  // The shell ignores TERM, says so through a FIFO, and becomes a sleep that still ignores it. Reading the FIFO
  // blocks until the child has written, so the test knows the trap is in place before it signals.
  const std::string fifo = log_path("stubborn") + ".fifo";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto i = group.start("stubborn", {"/bin/sh", "-c", "trap '' TERM; echo ready > " + fifo + "; exec sleep 30"},
                             log_path("stubborn"));
  {
    std::ifstream ready(fifo);
    std::string word;
    ready >> word;
    ASSERT_EQ(word, "ready");
  }
  ::unlink(fifo.c_str());
  group.stop_all(std::chrono::milliseconds(300));
  ASSERT_TRUE(group.child(i).exit.has_value());
  EXPECT_TRUE(group.child(i).exit->signaled);
  EXPECT_EQ(group.child(i).exit->code, SIGKILL);
  ASSERT_EQ(group.unclean_exit_pids().size(), 1u);
  EXPECT_EQ(group.unclean_exit_pids()[0], group.child(i).pid);
}

TEST(ProcessGroup, SigtermEndsAWellBehavedChild) {
  ProcessGroup group;
  const auto i = group.start("sleeper", {"/bin/sleep", "30"}, log_path("sleeper"));
  group.signal(i, SIGTERM);
  ASSERT_TRUE(group.wait(i, std::chrono::seconds(10)));
  EXPECT_TRUE(group.child(i).exit->signaled);
  EXPECT_EQ(group.child(i).exit->code, SIGTERM);
}

TEST(ProcessGroup, MissingExecutableExitsWith127) {
  ProcessGroup group;
  const auto i = group.start("missing", {"/nonexistent/binary"}, log_path("missing"));
  ASSERT_TRUE(group.wait(i, std::chrono::seconds(10)));
  EXPECT_EQ(group.child(i).exit->code, 127);
}

}  // namespace
}  // namespace swarm::orchestrator
