#pragma once
// Replaces a syscall on Fast DDS 2.9's discovery hot path by a per-thread cache (fastdds_thread_id.cpp says why).

namespace swarm::wire {

// Registers the fork handler of the cache. Every Participant calls it, which also links the replacement into
// every program that uses DDS.
void cache_fastdds_thread_ids();

// What the replacement returns on the calling thread (the kernel's thread id), for tests.
long fastdds_thread_id_for_tests();

}  // namespace swarm::wire
