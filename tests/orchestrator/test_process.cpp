// Child supervision: exit codes, signals, stop_all's grace period, order and SIGKILL fallback, PR_SET_PDEATHSIG, and
// what a child inherits.
#include "orchestrator/process.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace swarm::orchestrator {
namespace {

std::string log_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("swarm_test_proc_" + name + ".log")).string();
}

// Blocks until a child has written "ready" into `fifo` (its traps are then in place).
void await_ready(const std::string& fifo) {
  std::ifstream ready(fifo);
  std::string word;
  ready >> word;
  ASSERT_EQ(word, "ready");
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
  await_ready(fifo);
  ::unlink(fifo.c_str());
  group.stop_all(std::chrono::milliseconds(300));
  ASSERT_TRUE(group.child(i).exit.has_value());
  EXPECT_TRUE(group.child(i).exit->signaled);
  EXPECT_EQ(group.child(i).exit->code, SIGKILL);
  ASSERT_EQ(group.unclean_exit_pids().size(), 1u);
  EXPECT_EQ(group.unclean_exit_pids()[0], group.child(i).pid);
}

TEST(ProcessGroup, StopAllStopsAServiceLastWithItsOwnSignal) {
  ProcessGroup group;
  // A client that leaves a mark when it gets SIGTERM, and a service that, on SIGINT, says whether the client's
  // mark was already there. The service has no TERM trap: SIGTERM would kill it (exit "signal 15").
  const std::string mark = log_path("client") + ".mark";
  const std::string client_fifo = log_path("client") + ".fifo", service_fifo = log_path("service") + ".fifo";
  for (const auto& f : {mark, client_fifo, service_fifo}) ::unlink(f.c_str());
  ASSERT_EQ(::mkfifo(client_fifo.c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(service_fifo.c_str(), 0600), 0);
  const auto service = group.start(
      "service",
      {"/bin/sh", "-c",
       "trap 'if [ -e " + mark + " ]; then echo after; else echo before; fi; kill $!; exit 0' INT; echo ready > " +
           service_fifo + "; sleep 30 & wait $!"},
      log_path("service"), StopPolicy{SIGINT, true});
  const auto client = group.start(
      "client", {"/bin/sh", "-c", "trap 'touch " + mark + "; kill $!; exit 0' TERM; echo ready > " + client_fifo +
                                      "; sleep 30 & wait $!"},
      log_path("client"));
  await_ready(service_fifo);
  await_ready(client_fifo);
  group.stop_all(std::chrono::seconds(10));
  ASSERT_TRUE(group.child(client).exit.has_value());
  ASSERT_TRUE(group.child(service).exit.has_value());
  EXPECT_FALSE(group.child(service).exit->signaled) << "signal " << group.child(service).exit->code;
  EXPECT_EQ(group.child(service).exit->code, 0);
  EXPECT_TRUE(group.unclean_exit_pids().empty());
  std::ifstream in(log_path("service"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "after") << "the service was stopped before its client had exited";
  for (const auto& f : {mark, client_fifo, service_fifo}) ::unlink(f.c_str());
}

TEST(ProcessGroup, SigtermEndsAWellBehavedChild) {
  ProcessGroup group;
  const auto i = group.start("sleeper", {"/bin/sleep", "30"}, log_path("sleeper"));
  group.signal(i, SIGTERM);
  ASSERT_TRUE(group.wait(i, std::chrono::seconds(10)));
  EXPECT_TRUE(group.child(i).exit->signaled);
  EXPECT_EQ(group.child(i).exit->code, SIGTERM);
}

TEST(ProcessGroup, ChildInheritsOnlyItsStandardStreams) {
  // A descriptor of the orchestrator's without close-on-exec, as its DDS participant's sockets are; numbered
  // above those `ls` opens for itself.
  const int opened = ::open("/dev/null", O_RDONLY);
  ASSERT_GE(opened, 0);
  const int inherited = ::fcntl(opened, F_DUPFD, 100);
  ::close(opened);
  ASSERT_GE(inherited, 100);
  ProcessGroup group;
  const auto i = group.start("fds", {"/bin/sh", "-c", "ls /proc/self/fd"}, log_path("fds"));
  ASSERT_TRUE(group.wait(i, std::chrono::seconds(10)));
  ::close(inherited);
  EXPECT_EQ(group.child(i).exit->code, 0);
  std::ifstream in(log_path("fds"));
  std::vector<int> fds;
  for (int fd; in >> fd;) fds.push_back(fd);
  // 0, 1, 2 and the one `ls` opens to read the directory.
  EXPECT_LE(fds.size(), 4u);
  EXPECT_EQ(std::count(fds.begin(), fds.end(), inherited), 0) << "descriptor " << inherited << " was inherited";
}

TEST(ProcessGroup, MissingExecutableExitsWith127) {
  ProcessGroup group;
  const auto i = group.start("missing", {"/nonexistent/binary"}, log_path("missing"));
  ASSERT_TRUE(group.wait(i, std::chrono::seconds(10)));
  EXPECT_EQ(group.child(i).exit->code, 127);
}

}  // namespace
}  // namespace swarm::orchestrator
