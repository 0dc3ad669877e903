// DDS domains by allocation (domain_lock.hpp): concurrent holders get distinct domains, a released domain is free
// again, an explicit domain that is taken is refused with one precise line, and neither a child process nor a
// killed holder keeps a domain. Lock files in a scratch directory; no DDS.
#include "orchestrator/domain_lock.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>

#include "orchestrator/process.hpp"

namespace swarm::orchestrator {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("swarm_test_domains_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();  // not created: the allocator creates it
}

TEST(DomainLock, ConcurrentHoldersGetDistinctDomains) {
  const std::string dir = scratch("distinct");
  DomainLock a = DomainLock::first_free(dir, 10, 12);
  DomainLock b = DomainLock::first_free(dir, 10, 12);
  EXPECT_EQ(a.domain(), 10);
  EXPECT_EQ(b.domain(), 11);
  DomainLock c = DomainLock::first_free(dir, 10, 12);
  EXPECT_EQ(c.domain(), 12);
  try {
    DomainLock::first_free(dir, 10, 12);
    FAIL() << "a fourth holder got a domain of three";
  } catch (const DomainUnavailable& e) {
    EXPECT_EQ(std::string(e.what()),
              "no free DDS domain in 10..12: other runs on this host hold every one (locks in " + dir + ")");
  }
  fs::remove_all(dir);
}

TEST(DomainLock, DirectoryIsWorldWritableAndSticky) {
  const std::string dir = scratch("mode");
  DomainLock a = DomainLock::first_free(dir, 10, 10);
  struct stat st {};
  ASSERT_EQ(::stat(dir.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 01777u);
  fs::remove_all(dir);
}

TEST(DomainLock, ReleasedDomainIsFreeAgain) {
  const std::string dir = scratch("release");
  std::optional<DomainLock> a = DomainLock::first_free(dir, 10, 20);
  DomainLock b = DomainLock::first_free(dir, 10, 20);
  ASSERT_EQ(a->domain(), 10);
  ASSERT_EQ(b.domain(), 11);
  a.reset();
  EXPECT_EQ(DomainLock::first_free(dir, 10, 20).domain(), 10);
  EXPECT_EQ(DomainLock::exactly(dir, 10).domain(), 10);
  // A moved-from lock releases nothing; the moved-to one holds the domain until it goes.
  DomainLock moved = std::move(b);
  EXPECT_EQ(moved.domain(), 11);
  EXPECT_THROW(DomainLock::exactly(dir, 11), DomainUnavailable);
  fs::remove_all(dir);
}

TEST(DomainLock, ExplicitTakenDomainIsRefusedNamingTheHolder) {
  const std::string dir = scratch("explicit");
  DomainLock held = DomainLock::exactly(dir, 42);
  try {
    DomainLock::exactly(dir, 42);
    FAIL() << "domain 42 given twice";
  } catch (const DomainUnavailable& e) {
    EXPECT_EQ(std::string(e.what()), "DDS domain 42 is taken by another run on this host (pid " +
                                         std::to_string(::getpid()) + ", lock " + dir + "/42.lock)");
  }
  // An explicit domain counts for the allocator too.
  EXPECT_EQ(DomainLock::first_free(dir, 42, 43).domain(), 43);
  fs::remove_all(dir);
}

// Blocks until a child has written "ready" into `fifo`.
void await_ready(const std::string& fifo) {
  std::ifstream ready(fifo);
  std::string word;
  ready >> word;
  ASSERT_EQ(word, "ready");
}

TEST(DomainLock, ChildProcessesDoNotKeepTheDomain) {
  const std::string dir = scratch("child");
  const std::string fifo = dir + ".fifo";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ProcessGroup group;
  std::optional<DomainLock> run = DomainLock::exactly(dir, 50);
  // Started while the domain is held, as a run's world and agents are.
  const auto child = group.start("child", {"/bin/sh", "-c", "echo ready > " + fifo + "; exec sleep 60"}, dir + ".log");
  await_ready(fifo);
  run.reset();
  EXPECT_EQ(DomainLock::exactly(dir, 50).domain(), 50) << "the child still holds domain 50";
  group.signal(child, SIGKILL);
  group.wait(child, std::chrono::seconds(5));
  ::unlink(fifo.c_str());
  fs::remove_all(dir);
}

TEST(DomainLock, KilledHolderReleasesTheDomain) {
  const std::string dir = scratch("killed");
  const std::string fifo = dir + ".fifo";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  { DomainLock create_dir = DomainLock::exactly(dir, 60); }
  ProcessGroup group;
  // Another holder of the same lock file, as a run in another process is: the shell opens it, util-linux
  // flock(1) locks that descriptor, and the process that then holds it (sleep) is the one killed.
  const auto holder = group.start("holder",
                                  {"/bin/sh", "-c", "exec 9<" + domain_lock_path(dir, 60) +
                                                        " && /usr/bin/flock -n 9 && echo ready > " + fifo +
                                                        " && exec sleep 60"},
                                  dir + ".log");
  await_ready(fifo);
  EXPECT_THROW(DomainLock::exactly(dir, 60), DomainUnavailable);
  group.signal(holder, SIGKILL);
  ASSERT_TRUE(group.wait(holder, std::chrono::seconds(5)));
  EXPECT_EQ(DomainLock::exactly(dir, 60).domain(), 60);
  ::unlink(fifo.c_str());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace swarm::orchestrator
