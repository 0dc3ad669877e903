// The replacement of Fast DDS' WriterProxy::get_thread_id (idl/fastdds_thread_id.cpp) must return exactly what the
// original returns, the calling thread's kernel id, on every thread and in a forked child.
#include "idl/fastdds_thread_id.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <gtest/gtest.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <dlfcn.h>

#include <thread>

extern "C" int _ZNK8eprosima8fastrtps4rtps11WriterProxy13get_thread_idEv(const void*);

namespace swarm::wire {
namespace {

long kernel_thread_id() { return ::syscall(SYS_gettid); }

TEST(FastDdsThreadId, IsTheCallingThreadsKernelIdOnEveryThread) {
  cache_fastdds_thread_ids();
  EXPECT_EQ(fastdds_thread_id_for_tests(), kernel_thread_id());
  EXPECT_EQ(fastdds_thread_id_for_tests(), kernel_thread_id());  // cached, still right
  long seen = 0, expected = -1;
  std::thread other([&] {
    seen = fastdds_thread_id_for_tests();
    expected = kernel_thread_id();
  });
  other.join();
  EXPECT_EQ(seen, expected);
  EXPECT_NE(seen, fastdds_thread_id_for_tests());
}

TEST(FastDdsThreadId, AForkedChildSeesItsOwnId) {
  cache_fastdds_thread_ids();
  ASSERT_EQ(fastdds_thread_id_for_tests(), kernel_thread_id());  // the parent's id is cached now
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(fastdds_thread_id_for_tests() == kernel_thread_id() ? 0 : 1);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the child returned its parent's cached thread id";
}

// The definition replaces the library's: the dynamic linker resolves the symbol, for libfastrtps' PLT call as for
// anyone, to the first definition in load order, the program's own.
TEST(FastDdsThreadId, TheReplacementIsWhatFastDdsCalls) {
  // Uses libfastrtps, as every program of the project does, so that the program is linked against it (and loads
  // it) and exports its own definition; no participant is created.
  ASSERT_NE(eprosima::fastdds::dds::DomainParticipantFactory::get_instance(), nullptr);
  void* resolved = ::dlsym(RTLD_DEFAULT, "_ZNK8eprosima8fastrtps4rtps11WriterProxy13get_thread_idEv");
  ASSERT_NE(resolved, nullptr);
  EXPECT_EQ(resolved, reinterpret_cast<void*>(&_ZNK8eprosima8fastrtps4rtps11WriterProxy13get_thread_idEv));
  EXPECT_EQ(_ZNK8eprosima8fastrtps4rtps11WriterProxy13get_thread_idEv(nullptr), kernel_thread_id());
}

}  // namespace
}  // namespace swarm::wire
