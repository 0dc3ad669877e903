// Stale shared-memory removal, on a scratch directory laid out like /dev/shm after a SIGKILL.
#include "idl/shm_cleanup.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace swarm::wire {
namespace {

namespace fs = std::filesystem;

class ShmCleanup : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("swarm_shm_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void touch(const std::string& name) { std::ofstream(dir_ / name) << "x"; }
  bool exists(const std::string& name) const { return fs::exists(dir_ / name); }
  fs::path dir_;
};

TEST_F(ShmCleanup, RemovesUnlockedSegmentsAndPortsKeepsLockedOnes) {
  touch("fastrtps_0123456789abcdef");
  touch("fastrtps_0123456789abcdef_el");
  touch("fastrtps_port7411");
  touch("fastrtps_port7411_el");
  touch("sem.fastrtps_port7411_mutex");
  // A live owner holds the lock of this one.
  touch("fastrtps_fedcba9876543210");
  touch("fastrtps_fedcba9876543210_el");
  const int fd = ::open((dir_ / "fastrtps_fedcba9876543210_el").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_SH), 0);

  const ShmCleanupReport report = clean_stale_shm({}, dir_.string());
  EXPECT_FALSE(exists("fastrtps_0123456789abcdef"));
  EXPECT_FALSE(exists("fastrtps_0123456789abcdef_el"));
  EXPECT_FALSE(exists("fastrtps_port7411"));
  EXPECT_FALSE(exists("fastrtps_port7411_el"));
  EXPECT_FALSE(exists("sem.fastrtps_port7411_mutex"));
  EXPECT_TRUE(exists("fastrtps_fedcba9876543210"));
  EXPECT_TRUE(exists("fastrtps_fedcba9876543210_el"));
  EXPECT_EQ(report.removed.size(), 5u);
  ::close(fd);
}

TEST_F(ShmCleanup, RemovesDataSharingSegmentsOfDeadPidsOnly) {
  // GUID prefix bytes 4-5 are the pid's low 16 bits, little endian: pid 0x1ad8 -> "d8.1a".
  touch("fast_datasharing_01.0f.78.fd.d8.1a.35.f7.00.00.00.00_0.0.1.3");
  touch("fast_datasharing_01.0f.78.fd.d9.1a.35.f7.00.00.00.00_0.0.1.3");
  const ShmCleanupReport report = clean_stale_shm({0x1ad8}, dir_.string());
  EXPECT_FALSE(exists("fast_datasharing_01.0f.78.fd.d8.1a.35.f7.00.00.00.00_0.0.1.3"));
  EXPECT_TRUE(exists("fast_datasharing_01.0f.78.fd.d9.1a.35.f7.00.00.00.00_0.0.1.3"));
  EXPECT_EQ(report.removed.size(), 1u);
  EXPECT_EQ(list_fastdds_shm(dir_.string()).size(), 1u);
}

// The dry run names what the two clean-ups would remove, and removes nothing: a live owner's files and another
// process's data-sharing segments are not in it.
TEST_F(ShmCleanup, FindStaleNamesWhatCleanupWouldRemoveAndRemovesNothing) {
  touch("fastrtps_0123456789abcdef");
  touch("fastrtps_0123456789abcdef_el");
  touch("fastrtps_fedcba9876543210");
  touch("fastrtps_fedcba9876543210_el");
  const int fd = ::open((dir_ / "fastrtps_fedcba9876543210_el").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_SH), 0);
  touch("fast_datasharing_01.0f.78.fd.d8.1a.35.f7.00.00.00.00_0.0.1.3");
  touch("fast_datasharing_01.0f.78.fd.d9.1a.35.f7.00.00.00.00_0.0.1.3");
  touch("fastrtps_port7415");
  touch("sem.fastrtps_port7415_mutex");

  const std::vector<std::string> stale = find_stale_shm({0x1ad8}, dir_.string());
  const std::vector<std::string> expected = {"fast_datasharing_01.0f.78.fd.d8.1a.35.f7.00.00.00.00_0.0.1.3",
                                             "fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el",
                                             "fastrtps_port7415", "sem.fastrtps_port7415_mutex"};
  EXPECT_EQ(stale, expected);
  EXPECT_EQ(list_fastdds_shm(dir_.string()).size(), 8u);  // nothing removed
  ::close(fd);
}

TEST_F(ShmCleanup, RemovesPortsWhoseLockFileIsGone) {
  touch("fastrtps_port7415");  // orphan: no lock file
  touch("sem.fastrtps_port7415_mutex");
  touch("fastrtps_port7416");  // in use: has its lock file
  touch("fastrtps_port7416_el");
  touch("sem.fastrtps_port7416_mutex");
  touch("sem.fastrtps_port7417_mutex");  // a mutex whose port is gone
  const ShmCleanupReport report = remove_orphan_ports(dir_.string());
  EXPECT_FALSE(exists("fastrtps_port7415"));
  EXPECT_FALSE(exists("sem.fastrtps_port7415_mutex"));
  EXPECT_FALSE(exists("sem.fastrtps_port7417_mutex"));
  EXPECT_TRUE(exists("fastrtps_port7416"));
  EXPECT_TRUE(exists("fastrtps_port7416_el"));
  EXPECT_TRUE(exists("sem.fastrtps_port7416_mutex"));
  EXPECT_EQ(report.removed.size(), 3u);
}

TEST_F(ShmCleanup, LeavesOtherFilesAlone) {
  touch("unrelated_segment");
  touch("fastrtps_not_a_segment_el");
  clean_stale_shm({1, 2, 3}, dir_.string());
  EXPECT_TRUE(exists("unrelated_segment"));
  EXPECT_TRUE(exists("fastrtps_not_a_segment_el"));
}

}  // namespace
}  // namespace swarm::wire
