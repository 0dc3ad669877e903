#pragma once
// Topic names of the wire contract, ROS 2 style (`rt/` prefix) so ROS 2 tools and other DDS vendors can
// read them. The per-topic QoS lives in idl/qos.cpp; both are the contract documented in docs/wire.md.
#include <string>

namespace swarm::wire {

// Per robot, published by the world (or a hardware bridge), read by that robot's agent.
inline std::string sensors_topic(const std::string& robot) { return "rt/" + robot + "/sensors"; }
// Per robot, published by the agent, read by the world (or the bridge).
inline std::string command_topic(const std::string& robot) { return "rt/" + robot + "/cmd"; }
// Swarm-wide, published by the world, read by the orchestrator and any observer.
inline std::string world_status_topic() { return "rt/swarm/world_status"; }

// Lockstep fault gate (swarm_control.idl): the world asks, the orchestrator answers once the faults are applied.
inline std::string fault_gate_topic() { return "rt/swarm/fault_gate"; }
inline std::string fault_gate_done_topic() { return "rt/swarm/fault_gate_done"; }

}  // namespace swarm::wire
