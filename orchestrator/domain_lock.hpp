#pragma once
// DDS domains for concurrent runs on one host, by allocation: one lock file per domain id in a directory every
// run on the host agrees on (kDomainLockDir), taken with flock(LOCK_EX | LOCK_NB) and held for the run's whole
// life. The kernel releases a lock when its holder dies, even by SIGKILL, so a crashed run never holds a domain,
// and no stale file needs cleaning. The descriptor is close-on-exec and the orchestrator's children close
// everything but stdin, stdout and stderr (process.cpp), so no child keeps a run's domain past the run.
#include <stdexcept>
#include <string>

namespace swarm::orchestrator {

// The range `swarm run` allocates from when no --domain or SWARM_DOMAIN is given (documented in README.md).
constexpr int kFirstRunDomain = 10;
constexpr int kLastRunDomain = 209;
// Every domain id Fast DDS' default port mapping accepts (7400 + 250 * domain + offsets < 65536).
constexpr int kMaxDomain = 232;
// Shared by every run on the host; created world-writable with the sticky bit, like /tmp itself.
constexpr const char* kDomainLockDir = "/tmp/swarm-domains";

// A domain was asked for and could not be had; what() is one line for the user.
struct DomainUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class DomainLock {
 public:
  // The first free domain of first..last under dir. Throws DomainUnavailable if every one is held.
  static DomainLock first_free(const std::string& dir, int first, int last);
  // Exactly `domain`. Throws DomainUnavailable if another holder has it.
  static DomainLock exactly(const std::string& dir, int domain);

  DomainLock(DomainLock&& other) noexcept;
  DomainLock& operator=(DomainLock&& other) noexcept;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  ~DomainLock();  // releases the domain

  int domain() const { return domain_; }

 private:
  DomainLock(int fd, int domain) : fd_(fd), domain_(domain) {}
  int fd_ = -1;
  int domain_ = -1;
};

// The lock file of `domain` under dir.
std::string domain_lock_path(const std::string& dir, int domain);

}  // namespace swarm::orchestrator
