#include "idl/participant.hpp"

#include "idl/fastdds_thread_id.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <cstdio>
#include <cstdlib>

namespace swarm::wire {
namespace {
constexpr const char* kWorldUserData = "swarm-world run=";
constexpr std::size_t kTokenDigits = 16;

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

std::string format_run_token(std::uint64_t token) {
  char buffer[kTokenDigits + 1];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(token));
  return buffer;
}

std::optional<std::uint64_t> parse_run_token(const std::string& hex) {
  if (hex.empty() || hex.size() > kTokenDigits) return std::nullopt;
  std::uint64_t value = 0;
  for (char c : hex) {
    const int digit = hex_digit(c);
    if (digit < 0) return std::nullopt;
    value = (value << 4) | static_cast<std::uint64_t>(digit);
  }
  return value;
}

std::string world_user_data(std::uint64_t token) { return kWorldUserData + format_run_token(token); }

std::optional<std::uint64_t> run_token_from_user_data(const std::vector<std::uint8_t>& user_data) {
  const std::string text(user_data.begin(), user_data.end());
  const std::size_t start = std::char_traits<char>::length(kWorldUserData);
  if (text.compare(0, start, kWorldUserData) != 0 || text.size() < start + kTokenDigits) return std::nullopt;
  // Exactly 16 digits, then the end or a space: what world_user_data writes, with room for more fields.
  if (text.size() > start + kTokenDigits && text[start + kTokenDigits] != ' ') return std::nullopt;
  return parse_run_token(text.substr(start, kTokenDigits));
}

int default_domain() {
  if (const char* env = std::getenv("SWARM_DOMAIN")) return std::atoi(env);
  return 42;
}

bool shm_transport_from_environment() {
  const char* env = std::getenv("SWARM_SHM_TRANSPORT");
  return env != nullptr && std::string(env) == "on";
}

std::optional<Transport> transport_from_string(const std::string& name) {
  if (name == "udp") return Transport::Udp;
  if (name == "datasharing" || name == "shm") return Transport::DataSharing;
  return std::nullopt;
}

const char* to_string(Transport transport) { return transport == Transport::Udp ? "udp" : "datasharing"; }

Transport transport_from_environment() {
  const char* env = std::getenv("SWARM_TRANSPORT");
  if (env == nullptr || *env == '\0') return Transport::Udp;
  if (auto transport = transport_from_string(env)) return *transport;
  throw WireError(std::string("SWARM_TRANSPORT='") + env + "' (allowed: udp, datasharing)");
}

// Hands discovery's participant events to ParticipantOptions::on_participant. Installed with an empty status
// mask, so that no reader's or writer's status ever falls through to it (Fast DDS calls
// on_participant_discovery whatever the mask).
class Participant::DiscoveryListener : public dds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(std::function<void(const ParticipantAnnouncement&)> hook) : hook_(std::move(hook)) {}
  void on_participant_discovery(dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    ParticipantAnnouncement out;
    switch (info.status) {
      case Info::DISCOVERED_PARTICIPANT: out.status = ParticipantAnnouncement::Status::Discovered; break;
      case Info::CHANGED_QOS_PARTICIPANT: out.status = ParticipantAnnouncement::Status::Changed; break;
      case Info::REMOVED_PARTICIPANT:
      case Info::DROPPED_PARTICIPANT:
      default: out.status = ParticipantAnnouncement::Status::Left; break;
    }
    const auto& prefix = info.info.m_guid.guidPrefix.value;
    std::copy(std::begin(prefix), std::end(prefix), out.guid_prefix.begin());
    out.user_data = info.info.m_userData.data_vec();
    hook_(out);
  }

 private:
  std::function<void(const ParticipantAnnouncement&)> hook_;
};

Participant::Participant(const ParticipantOptions& options)
    : udp_only_(options.udp_only || transport_from_environment() == Transport::Udp) {
  cache_fastdds_thread_ids();
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
  factory->get_default_participant_qos(qos);  // honours an XML profile given by FASTRTPS_DEFAULT_PROFILES_FILE
  qos.name(options.name);
  // Past ~100 participants on one host the default 100 port tries run out and a participant silently gets no
  // unicast port (docs/fast-dds-facts.md, "Discovery").
  qos.wire_protocol().builtin.mutation_tries = 1000;
  // A starved 2-core host may not serve a participant's announcements within the default 20 s lease; robot
  // death is detected per writer through the 1 s command liveliness lease, not through this one.
  qos.wire_protocol().builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(60, 0);
  qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(5, 0);
  // Fast DDS preallocates one 64 KB send buffer per thread that might send (14 here: 896 KB, zeroed, so
  // resident in every agent). A participant here mostly sends from one thread: four, and one more (kept) only
  // when a send finds them all taken, so no send ever waits for a buffer.
  qos.allocation().send_buffers.preallocated_number = 4;
  qos.allocation().send_buffers.dynamic = true;
  // Transports. UDPv4 alone, for every participant, in both modes of SWARM_TRANSPORT:
  // - under Udp (the default) it carries everything, and no process maps any memory another one locks
  //   (participant.hpp says why that matters; docs/robustness.md has the measurements);
  // - under DataSharing, readings and commands go through data-sharing (the reader takes the sample from the
  //   writer's own segment; no transport is involved), so the built-in shared-memory transport would carry only
  //   discovery. Over UDPv4 loopback instead, measured at 400 agents (bench/RESULTS.md, 2026-12-17): start-up
  //   15-17 s instead of 38-45 s, agents 1.1-1.4 MB smaller, 3 fewer threads each, the world 45 MB smaller.
  //   SWARM_SHM_TRANSPORT=on brings the built-in transports back, for comparison.
  // udp_only also turns data-sharing off (create_writer, create_reader).
  if (udp_only_ || !shm_transport_from_environment()) {
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->receiveBufferSize = options.receive_buffer_bytes;
    qos.transport().user_transports.push_back(udp);
  }
  if (!options.user_data.empty()) {
    qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(options.user_data.begin(),
                                                                          options.user_data.end()));
  }
  if (options.on_participant) {
    discovery_listener_ = std::make_unique<DiscoveryListener>(options.on_participant);
    participant_ = factory->create_participant(options.domain, qos, discovery_listener_.get(), dds::StatusMask::none());
  } else {
    participant_ = factory->create_participant(options.domain, qos);
  }
  if (participant_ == nullptr) {
    throw WireError("cannot create DDS participant '" + options.name + "' on domain " +
                    std::to_string(options.domain));
  }
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw WireError("cannot create DDS publisher/subscriber for '" + options.name + "'");
  }
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

dds::Topic* Participant::find_or_create_topic(const std::string& name, dds::TypeSupport& type) {
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  if (participant_->find_type(type.get_type_name()).empty()) {
    if (type.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      throw WireError("cannot register type " + type.get_type_name());
    }
  }
  dds::Topic* topic = participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw WireError("cannot create topic " + name);
  topics_.emplace(name, topic);
  return topic;
}

dds::DataWriter* Participant::create_writer(dds::Topic* topic, const dds::DataWriterQos& qos,
                                            dds::DataWriterListener* listener) {
  dds::DataWriterQos effective = qos;
  if (udp_only_) effective.data_sharing().off();  // data-sharing is shared memory too
  dds::DataWriter* writer = publisher_->create_datawriter(topic, effective, listener);
  if (writer == nullptr) throw WireError("cannot create writer on " + topic->get_name());
  return writer;
}

dds::DataReader* Participant::create_reader(dds::Topic* topic, const dds::DataReaderQos& qos,
                                            dds::DataReaderListener* listener) {
  dds::DataReaderQos effective = qos;
  if (udp_only_) effective.data_sharing().off();
  dds::DataReader* reader = subscriber_->create_datareader(topic, effective, listener);
  if (reader == nullptr) throw WireError("cannot create reader on " + topic->get_name());
  return reader;
}

void Participant::delete_writer(dds::DataWriter* writer) {
  if (writer != nullptr && participant_ != nullptr) publisher_->delete_datawriter(writer);
}

void Participant::delete_reader(dds::DataReader* reader) {
  if (reader != nullptr && participant_ != nullptr) subscriber_->delete_datareader(reader);
}

}  // namespace swarm::wire
