#include "idl/shm_cleanup.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>

namespace swarm::wire {
namespace {

namespace fs = std::filesystem;

// True if some process holds a lock on `path` (Fast DDS keeps its `_el` lock files locked while alive).
bool locked_by_someone(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_APPEND);
  if (fd < 0) return true;  // cannot tell: leave it alone
  const bool locked = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  if (!locked) ::flock(fd, LOCK_UN);
  ::close(fd);
  return locked;
}

// Removes `name` and reports it; with `apply` false (a dry run) only reports it if it exists.
void remove(const fs::path& dir, const std::string& name, ShmCleanupReport& report, bool apply = true) {
  std::error_code ec;
  if (apply ? fs::remove(dir / name, ec) : fs::exists(dir / name, ec)) report.removed.push_back(name);
}

}  // namespace

std::vector<std::string> list_fastdds_shm(const std::string& directory) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0 || name.rfind("fast_datasharing_", 0) == 0 ||
        name.rfind("sem.fastrtps_", 0) == 0) {
      names.push_back(name);
    }
  }
  return names;
}

namespace {

ShmCleanupReport orphan_ports(const std::string& directory, bool apply) {
  ShmCleanupReport report;
  const fs::path dir(directory);
  static const std::regex port("^fastrtps_port[0-9]{1,5}$");
  static const std::regex mutex("^sem\\.(fastrtps_port[0-9]{1,5})_mutex$");
  std::error_code ec;
  for (const std::string& name : list_fastdds_shm(directory)) {
    std::smatch m;
    if (std::regex_match(name, port)) {
      if (!fs::exists(dir / (name + "_el"), ec)) {
        remove(dir, name, report, apply);
        remove(dir, "sem." + name + "_mutex", report, apply);
      }
    } else if (std::regex_match(name, m, mutex)) {
      if (!fs::exists(dir / m[1].str(), ec) && !fs::exists(dir / (m[1].str() + "_el"), ec)) {
        remove(dir, name, report, apply);
      }
    }
  }
  return report;
}

ShmCleanupReport stale_segments(const std::vector<pid_t>& dead_pids, const std::string& directory, bool apply) {
  ShmCleanupReport report;
  const fs::path dir(directory);
  static const std::regex segment_lock("^fastrtps_[0-9a-z]{16}_el$");
  static const std::regex port_lock("^fastrtps_port[0-9]{1,5}_el$");
  static const std::regex datasharing(
      "^fast_datasharing_[0-9a-f]{2}\\.[0-9a-f]{2}\\.[0-9a-f]{2}\\.[0-9a-f]{2}\\.([0-9a-f]{2})\\.([0-9a-f]{2})\\..*");
  for (const std::string& name : list_fastdds_shm(directory)) {
    std::smatch m;
    if (std::regex_match(name, segment_lock) || std::regex_match(name, port_lock)) {
      if (locked_by_someone(dir / name)) continue;
      const std::string base = name.substr(0, name.size() - 3);
      remove(dir, base, report, apply);
      remove(dir, name, report, apply);
      if (std::regex_match(name, port_lock)) remove(dir, "sem." + base + "_mutex", report, apply);
    } else if (std::regex_match(name, m, datasharing)) {
      const unsigned low = static_cast<unsigned>(std::stoul(m[1].str(), nullptr, 16));
      const unsigned high = static_cast<unsigned>(std::stoul(m[2].str(), nullptr, 16));
      const unsigned pid_bits = low | (high << 8);
      for (pid_t pid : dead_pids) {
        if ((static_cast<unsigned>(pid) & 0xffffu) == pid_bits) {
          remove(dir, name, report, apply);
          break;
        }
      }
    }
  }
  return report;
}

}  // namespace

ShmCleanupReport remove_orphan_ports(const std::string& directory) { return orphan_ports(directory, true); }

ShmCleanupReport clean_stale_shm(const std::vector<pid_t>& dead_pids, const std::string& directory) {
  return stale_segments(dead_pids, directory, true);
}

std::vector<std::string> find_stale_shm(const std::vector<pid_t>& dead_pids, const std::string& directory) {
  std::vector<std::string> out = stale_segments(dead_pids, directory, false).removed;
  for (auto& name : orphan_ports(directory, false).removed) out.push_back(std::move(name));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace swarm::wire
