#include "idl/qos.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

namespace swarm::wire {
namespace dds = eprosima::fastdds::dds;

namespace {

eprosima::fastrtps::Duration_t seconds(double s) {
  const auto whole = static_cast<int32_t>(std::floor(s));
  return eprosima::fastrtps::Duration_t(whole, static_cast<uint32_t>((s - whole) * 1e9));
}

// Keep-last 1 (only the newest tick matters to a controller), bounded to one sample.
template <class Qos>
void keep_last_one(Qos& qos) {
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.resource_limits().max_samples = 1;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = 1;
}

// Best effort and volatile by default: every reading and command carries its tick, so the world sees what is
// missing and repairs it itself (it writes the readings again to an agent that owes their answer, docs/wire.md
// "Repair"). A reliable writer costs a heartbeat and an acknack per sample through the transport's threads,
// about half the lockstep tick rate at 100 agents (bench/RESULTS.md). SWARM_DELIVERY=reliable brings back
// reliable, transient-local delivery for comparison.
template <class Qos>
void tick_delivery(Qos& qos) {
  keep_last_one(qos);
  if (delivery_from_environment() == Delivery::Reliable) {
    qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  } else {
    qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
    qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  }
}

// Only meaningful for the reliable variant: a lost sample is repaired when a heartbeat makes the reader ask for
// it, and Fast DDS' default period is 3 s.
void fast_repair(dds::DataWriterQos& qos) {
  qos.reliable_writer_qos().times.heartbeatPeriod = seconds(kRepairHeartbeatSeconds);
  qos.reliable_writer_qos().times.nackResponseDelay = seconds(0.001);
}

}  // namespace

Delivery delivery_from_environment() {
  const char* env = std::getenv("SWARM_DELIVERY");
  return env != nullptr && std::string(env) == "reliable" ? Delivery::Reliable : Delivery::BestEffort;
}

dds::DataWriterQos sensors_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  tick_delivery(qos);
  // Synchronous publishing keeps the tick in the caller's thread instead of waking an asynchronous sender per
  // sample.
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  fast_repair(qos);
  return qos;
}

dds::DataReaderQos sensors_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  tick_delivery(qos);
  return qos;
}

// No DDS liveliness lease: with a finite lease, Fast DDS 2.9 asserts the writer's liveliness for every sample a
// reader takes in, in a scan over every remote writer the participant tracks (O(N) per command, O(N^2) per tick:
// a fifth of the world's CPU at 100 agents), and the discovery server relays every agent's announcements. The
// world judges an agent by its answers instead (liveliness_timeout), and a writer that leaves is still reported.
dds::DataWriterQos command_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  tick_delivery(qos);
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  fast_repair(qos);
  return qos;
}

dds::DataReaderQos command_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  tick_delivery(qos);
  // The topic has no key, so all its writers share one instance: with a depth of 1, a second writer (a
  // duplicate agent, a rogue participant) could replace the owner's command before the listener takes it.
  // Every sample is taken and judged by the world, which keeps only the owner's newest.
  qos.history().depth = kCommandReaderDepth;
  qos.resource_limits().max_samples = kCommandReaderDepth;
  qos.resource_limits().max_samples_per_instance = kCommandReaderDepth;
  return qos;
}

dds::DataWriterQos status_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.data_sharing().off();  // observers read it over UDP (ParticipantOptions::udp_only)
  return qos;
}

dds::DataReaderQos status_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.data_sharing().off();
  return qos;
}

dds::DataWriterQos control_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.data_sharing().off();
  fast_repair(qos);  // a gate holds the whole run: a lost sample must not wait for the default 3 s heartbeat
  return qos;
}

dds::DataReaderQos control_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.data_sharing().off();
  return qos;
}

}  // namespace swarm::wire
