#include "idl/qos.hpp"

#include <cmath>

namespace swarm::wire {
namespace dds = eprosima::fastdds::dds;

namespace {

eprosima::fastrtps::Duration_t seconds(double s) {
  const auto whole = static_cast<int32_t>(std::floor(s));
  return eprosima::fastrtps::Duration_t(whole, static_cast<uint32_t>((s - whole) * 1e9));
}

template <class Qos>
void reliable_keep_last_one(Qos& qos, dds::DurabilityQosPolicyKind durability) {
  qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.durability().kind = durability;
  qos.resource_limits().max_samples = 1;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = 1;
}

// A reliable writer repairs a lost sample only when a heartbeat makes the reader ask for it again. The Fast DDS
// default period is 3 s, three times the lockstep tick deadline and thirty 10 Hz ticks: a datagram lost on `lo`
// or a full shared-memory port would cost a missed tick. Every write piggybacks a heartbeat (keep-last 1 is full
// after each write), so the periodic one only runs while a sample is unacknowledged, and costs nothing when
// nothing is lost.
void fast_repair(dds::DataWriterQos& qos) {
  qos.reliable_writer_qos().times.heartbeatPeriod = seconds(kRepairHeartbeatSeconds);
  qos.reliable_writer_qos().times.nackResponseDelay = seconds(0.001);
}

}  // namespace

dds::DataWriterQos sensors_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  reliable_keep_last_one(qos, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  // One writer per reader: no heartbeat piggyback storm, and synchronous publishing keeps the tick in the
  // caller's thread instead of waking an asynchronous sender per sample.
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  fast_repair(qos);
  return qos;
}

dds::DataReaderQos sensors_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  reliable_keep_last_one(qos, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  return qos;
}

dds::DataWriterQos command_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  reliable_keep_last_one(qos, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = seconds(kCommandLivelinessLeaseSeconds);
  qos.liveliness().announcement_period = seconds(kCommandLivelinessLeaseSeconds / 4.0);
  fast_repair(qos);
  return qos;
}

dds::DataReaderQos command_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  reliable_keep_last_one(qos, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  // The topic has no key, so all its writers share one instance: with a depth of 1, a second writer (a
  // duplicate agent, a rogue participant) could replace the owner's command before the listener takes it.
  // Every sample is taken and judged by the world, which keeps only the owner's newest.
  qos.history().depth = kCommandReaderDepth;
  qos.resource_limits().max_samples = kCommandReaderDepth;
  qos.resource_limits().max_samples_per_instance = kCommandReaderDepth;
  qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = seconds(kCommandLivelinessLeaseSeconds);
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

}  // namespace swarm::wire
