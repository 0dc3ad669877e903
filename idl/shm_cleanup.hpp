#pragma once
// Fast DDS's shared-memory transport leaves files in /dev/shm when a process dies without closing its
// participant (SIGKILL, abort). This removes exactly what dead processes left:
//  - transport segments and ports whose lock file (`*_el`) no live process holds (what `fastdds shm clean`
//    does), and
//  - data-sharing segments (`fast_datasharing_<guid prefix>_<entity>`) of the given dead processes: bytes 4-5
//    of a Fast DDS GUID prefix are the low 16 bits of the owner's pid, and these segments have no lock file.
#include <sys/types.h>

#include <string>
#include <vector>

namespace swarm::wire {

struct ShmCleanupReport {
  std::vector<std::string> removed;  // file names under the directory
};

// `directory` is /dev/shm outside tests.
ShmCleanupReport clean_stale_shm(const std::vector<pid_t>& dead_pids, const std::string& directory = "/dev/shm");

// Port segments (`fastrtps_port<N>` and its `sem.*_mutex`) whose lock file is gone. Fast DDS leaves these
// when a process that had the port open was killed: the port's reference count in shared memory never drops
// to zero, so the last process to close it does not remove it. A port in use always has its `_el` lock file,
// so only lock-less ports are removed; call this when the processes that used them have exited.
ShmCleanupReport remove_orphan_ports(const std::string& directory = "/dev/shm");

// What clean_stale_shm(dead_pids) and remove_orphan_ports() would remove, removing nothing: the files no live
// process holds, and the data-sharing segments of `dead_pids`. Files of other live processes are not in it, so a
// test can check that a run left nothing behind while other DDS programs run on the machine.
std::vector<std::string> find_stale_shm(const std::vector<pid_t>& dead_pids, const std::string& directory = "/dev/shm");

// The Fast DDS files in `directory` (for tests and for the orchestrator's final check).
std::vector<std::string> list_fastdds_shm(const std::string& directory = "/dev/shm");

}  // namespace swarm::wire
