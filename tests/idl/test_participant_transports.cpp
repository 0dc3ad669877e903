// What a participant maps in /dev/shm (idl/participant.cpp, docs/wire.md "Participants"): by default, and with
// SWARM_TRANSPORT=udp, nothing at all; with SWARM_TRANSPORT=datasharing no shared-memory transport segment or port
// but a data-sharing segment for each writer; with SWARM_SHM_TRANSPORT=on as well, the built-in shared-memory
// transport is back.
#include "idl/participant.hpp"

#include <gtest/gtest.h>
#include <swarm_msgs/swarm_msgsPubSubTypes.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "idl/qos.hpp"
#include "idl/topics.hpp"
#include "../scoped_env.hpp"

namespace swarm::wire {
namespace {

namespace msg = swarm_msgs::msg;

// The /dev/shm files this process maps whose name starts with `prefix`.
int mapped(const std::string& prefix) {
  std::ifstream maps("/proc/self/maps");
  int n = 0;
  for (std::string line; std::getline(maps, line);) {
    if (line.find("/dev/shm/" + prefix) != std::string::npos) ++n;
  }
  return n;
}

using testing::ScopedEnv;

int domain() { return 150 + static_cast<int>(::getpid() % 50); }

// The shared-memory transport maps its own port (fastrtps_port<N>) as soon as the participant exists, and
// data-sharing a segment per writer as soon as the writer exists.
struct Mapped {
  int transport = 0;    // fastrtps_*: transport segments and ports
  int datasharing = 0;  // fast_datasharing_*
};

Mapped with_a_command_writer() {
  Participant participant(ParticipantOptions{domain(), "swarm_test_transports"});
  Writer<msg::FootBotCommand, msg::FootBotCommandPubSubType> writer(participant, command_topic("fb0"),
                                                                     command_writer_qos());
  return {mapped("fastrtps_"), mapped("fast_datasharing_")};
}

TEST(ParticipantTransports, DefaultMapsNothingInDevShm) {
  ASSERT_EQ(std::getenv("SWARM_SHM_TRANSPORT"), nullptr);
  ASSERT_EQ(std::getenv("SWARM_TRANSPORT"), nullptr);
  EXPECT_EQ(transport_from_environment(), Transport::Udp);
  const Mapped m = with_a_command_writer();
  EXPECT_EQ(m.transport, 0);
  EXPECT_EQ(m.datasharing, 0);
}

TEST(ParticipantTransports, UdpMapsNothingInDevShm) {
  ScopedEnv udp("SWARM_TRANSPORT", "udp");
  const Mapped m = with_a_command_writer();
  EXPECT_EQ(m.transport, 0);
  EXPECT_EQ(m.datasharing, 0);
}

TEST(ParticipantTransports, DataSharingIsOptInAndLeavesDiscoveryOnUdp) {
  for (const char* name : {"datasharing", "shm"}) {
    ScopedEnv on("SWARM_TRANSPORT", name);
    const Mapped m = with_a_command_writer();
    EXPECT_EQ(m.transport, 0) << name;
    EXPECT_GE(m.datasharing, 1) << name;
    EXPECT_EQ(mapped("fast_datasharing_"), 0) << name;  // the writer's segment went with it
  }
}

TEST(ParticipantTransports, ShmTransportOnBringsTheBuiltInSharedMemoryTransportBack) {
  ScopedEnv datasharing("SWARM_TRANSPORT", "datasharing");
  ScopedEnv on("SWARM_SHM_TRANSPORT", "on");
  const Mapped m = with_a_command_writer();
  EXPECT_GE(m.transport, 1);
  EXPECT_GE(m.datasharing, 1);
}

TEST(ParticipantTransports, AnUnknownTransportIsAnErrorNamingTheAllowedOnes) {
  ScopedEnv bad("SWARM_TRANSPORT", "carrier-pigeon");
  try {
    transport_from_environment();
    FAIL() << "no error";
  } catch (const WireError& e) {
    EXPECT_EQ(std::string(e.what()), "SWARM_TRANSPORT='carrier-pigeon' (allowed: udp, datasharing)");
  }
}

}  // namespace
}  // namespace swarm::wire
