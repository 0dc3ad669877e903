#include "orchestrator/domain_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <utility>

namespace swarm::orchestrator {

namespace {

void ensure_dir(const std::string& dir) {
  if (::mkdir(dir.c_str(), 01777) == 0) {
    // mkdir's mode went through the umask; every user's runs must be able to add lock files.
    ::chmod(dir.c_str(), 01777);
    return;
  }
  if (errno != EEXIST) {
    throw DomainUnavailable("cannot create the DDS domain lock directory " + dir + ": " + std::strerror(errno));
  }
}

// An open descriptor of domain's lock file. Opened without O_CREAT first: with fs.protected_regular, O_CREAT on
// another user's file in a sticky world-writable directory fails even though the file exists. Read-only will
// do when the file is another user's: flock needs no write access (only the holder's pid goes unwritten).
int open_lock_file(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0 && errno == ENOENT) {
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd >= 0) ::fchmod(fd, 0666);
  }
  if (fd < 0 && errno == EACCES) fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw DomainUnavailable("cannot open " + path + ": " + std::strerror(errno));
  return fd;
}

// The holder's pid as it wrote it into the file, for the message; "" if unknown.
std::string holder_of(const std::string& path) {
  std::ifstream in(path);
  std::string pid;
  in >> pid;
  return pid;
}

// The domain's lock, or -1 if someone holds it.
int try_lock(const std::string& dir, int domain) {
  const std::string path = domain_lock_path(dir, domain);
  const int fd = open_lock_file(path);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd);
    if (error == EWOULDBLOCK) return -1;
    throw DomainUnavailable("cannot lock " + path + ": " + std::strerror(error));
  }
  // Only informative (who holds it, for the refusal message); the lock itself is the flock.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, pid.data(), pid.size(), 0);
  return fd;
}

}  // namespace

std::string domain_lock_path(const std::string& dir, int domain) {
  return dir + "/" + std::to_string(domain) + ".lock";
}

DomainLock DomainLock::first_free(const std::string& dir, int first, int last) {
  ensure_dir(dir);
  for (int domain = first; domain <= last; ++domain) {
    const int fd = try_lock(dir, domain);
    if (fd >= 0) return DomainLock(fd, domain);
  }
  throw DomainUnavailable("no free DDS domain in " + std::to_string(first) + ".." + std::to_string(last) +
                          ": other runs on this host hold every one (locks in " + dir + ")");
}

DomainLock DomainLock::exactly(const std::string& dir, int domain) {
  ensure_dir(dir);
  const int fd = try_lock(dir, domain);
  if (fd >= 0) return DomainLock(fd, domain);
  const std::string path = domain_lock_path(dir, domain);
  const std::string pid = holder_of(path);
  throw DomainUnavailable("DDS domain " + std::to_string(domain) + " is taken by another run on this host (" +
                          (pid.empty() ? "" : "pid " + pid + ", ") + "lock " + path + ")");
}

DomainLock::DomainLock(DomainLock&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), domain_(std::exchange(other.domain_, -1)) {}

DomainLock& DomainLock::operator=(DomainLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    domain_ = std::exchange(other.domain_, -1);
  }
  return *this;
}

// Closing the last descriptor of the open file releases the flock; the file stays, for the next run.
DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace swarm::orchestrator
