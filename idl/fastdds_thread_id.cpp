// Fast DDS 2.9 as Debian builds it keeps its assertions, and one of them sits on a hot path of discovery:
// WriterProxy::received_change_set() checks that the calling thread owns the reader's mutex, and asks the kernel
// for the thread id (syscall(SYS_gettid)) to do so, once per sequence number. A GAP message names ranges of
// sequence numbers, and a discovery server's GAPs to a client cover every endpoint of every other participant
// that does not concern it: at 100 agents the agents spent about 70 % of their start-up CPU in that syscall
// (perf, bench/RESULTS.md), and start-up is CPU-bound on 2 cores.
//
// libfastrtps calls the function through its PLT, so a definition in the executable takes its place (the same
// symbol interposition as world/physics/ground_physics.cpp does for Box2D's timers). This one returns the same
// value, the calling thread's kernel id, cached per thread. A fork copies the forking thread's cache into the
// child, whose thread has another id, so the child drops its copy (pthread_atfork).
#include "idl/fastdds_thread_id.hpp"

#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace {

thread_local long cached_thread_id = 0;

long calling_thread_id() {
  if (cached_thread_id == 0) cached_thread_id = ::syscall(SYS_gettid);
  return cached_thread_id;
}

}  // namespace

// int eprosima::fastrtps::rtps::WriterProxy::get_thread_id() const, Fast DDS 2.9 (CODEABI_1.0). The class is not
// in the installed headers, so the member is defined by its mangled name: a const member function without
// arguments takes `this` as its only argument in the x86-64 System V ABI.
extern "C" int _ZNK8eprosima8fastrtps4rtps11WriterProxy13get_thread_idEv(const void* /*this*/) {
  return static_cast<int>(calling_thread_id());
}

namespace swarm::wire {

void cache_fastdds_thread_ids() {
  static const bool registered = [] {
    ::pthread_atfork(nullptr, nullptr, [] { cached_thread_id = 0; });
    return true;
  }();
  (void)registered;
}

long fastdds_thread_id_for_tests() { return calling_thread_id(); }

}  // namespace swarm::wire
