#pragma once
// QoS per topic, written down in one place. Every process takes its reader and writer QoS from here, so a
// change of the contract is one edit. A Fast DDS XML profile (deploy/fastdds/) can still override them at
// run time through FASTRTPS_DEFAULT_PROFILES_FILE for experiments.
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace swarm::wire {

// How the per-tick topics (readings, commands) are delivered. BestEffort (the default): volatile, and the world
// repairs what is lost by writing the readings again to an agent that owes their answer (docs/wire.md). Reliable
// (SWARM_DELIVERY=reliable): reliable and transient-local, repaired by Fast DDS; kept to measure the difference.
enum class Delivery { BestEffort, Reliable };
Delivery delivery_from_environment();

// Heartbeat period of the sensor and command writers when they are reliable: the longest a lost sample waits for
// its repair.
constexpr double kRepairHeartbeatSeconds = 0.05;

// Sensor readings, world -> agent: keep-last 1, best effort (see Delivery). Only the newest tick matters.
eprosima::fastdds::dds::DataWriterQos sensors_writer_qos();
eprosima::fastdds::dds::DataReaderQos sensors_reader_qos();

// Samples the world's command reader holds per robot before its listener takes them (see command_reader_qos).
constexpr int kCommandReaderDepth = 16;

// Commands, agent -> world: keep-last 1, best effort (see Delivery), no liveliness lease (qos.cpp says why).
// The reader keeps the last kCommandReaderDepth, so that other writers on the topic cannot evict the owner's.
eprosima::fastdds::dds::DataWriterQos command_writer_qos();
eprosima::fastdds::dds::DataReaderQos command_reader_qos();

// World status, world -> observers: best effort, keep-last 1, no data-sharing. A lost status is replaced by
// the next one; observers join over UDP only so that killing one never leaves shared memory behind.
eprosima::fastdds::dds::DataWriterQos status_writer_qos();
eprosima::fastdds::dds::DataReaderQos status_reader_qos();

// Fault gate, world <-> orchestrator, both directions (swarm_control.idl): reliable and transient-local, keep-last
// 1, no data-sharing. Every gate waits for its answer, so none may be lost, and a reader that matches late still
// gets the newest; the orchestrator's participant is UDP only.
eprosima::fastdds::dds::DataWriterQos control_writer_qos();
eprosima::fastdds::dds::DataReaderQos control_reader_qos();

}  // namespace swarm::wire
