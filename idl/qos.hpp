#pragma once
// QoS per topic, written down in one place. Every process takes its reader and writer QoS from here, so a
// change of the contract is one edit. A Fast DDS XML profile (deploy/fastdds/) can still override them at
// run time through FASTRTPS_DEFAULT_PROFILES_FILE for experiments.
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace swarm::wire {

// How long a command writer may stay silent before the world's reader sees it as not alive. Agents assert
// liveliness automatically; a killed agent is noticed within this lease.
constexpr double kCommandLivelinessLeaseSeconds = 1.0;

// Heartbeat period of the reliable sensor and command writers: the longest a lost sample waits for its repair.
constexpr double kRepairHeartbeatSeconds = 0.05;

// Sensor readings, world -> agent: reliable, keep-last 1, transient-local. Only the newest tick matters,
// and transient-local hands that newest sample to an agent that matches late or restarts (a volatile writer
// would lose tick 0 to a reader that matched after the write).
eprosima::fastdds::dds::DataWriterQos sensors_writer_qos();
eprosima::fastdds::dds::DataReaderQos sensors_reader_qos();

// Samples the world's command reader holds per robot before its listener takes them (see command_reader_qos).
constexpr int kCommandReaderDepth = 16;

// Commands, agent -> world: reliable, keep-last 1, transient-local, automatic liveliness with a 1 s lease.
// The reader keeps the last kCommandReaderDepth, so that other writers on the topic cannot evict the owner's.
eprosima::fastdds::dds::DataWriterQos command_writer_qos();
eprosima::fastdds::dds::DataReaderQos command_reader_qos();

// World status, world -> observers: best effort, keep-last 1, no data-sharing. A lost status is replaced by
// the next one; observers join over UDP only so that killing one never leaves shared memory behind.
eprosima::fastdds::dds::DataWriterQos status_writer_qos();
eprosima::fastdds::dds::DataReaderQos status_reader_qos();

}  // namespace swarm::wire
