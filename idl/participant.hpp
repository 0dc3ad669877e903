#pragma once
// The one way every process of the swarm (world, agents, orchestrator, bridges) joins DDS: a participant
// configured for many processes on one host (see docs/wire.md), and typed writers and readers whose QoS
// comes from idl/qos.hpp. RAII throughout: destroying a Participant deletes everything it created, which
// also releases its shared-memory segments.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace swarm::wire {

namespace dds = eprosima::fastdds::dds;

struct WireError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What discovery says about another participant of the domain (ParticipantOptions::on_participant).
struct ParticipantAnnouncement {
  enum class Status { Discovered, Changed, Left };
  Status status = Status::Discovered;
  std::array<std::uint8_t, 12> guid_prefix{};
  std::vector<std::uint8_t> user_data;  // its USER_DATA QoS, as it announces it
};

struct ParticipantOptions {
  // Not an aggregate, so that a brace initialiser may leave out the options it does not need.
  ParticipantOptions(int domain_id = 0, std::string participant_name = "swarm", bool udp = false,
                     std::string announced = {})
      : domain(domain_id), name(std::move(participant_name)), udp_only(udp), user_data(std::move(announced)) {}
  int domain = 0;
  std::string name = "swarm";
  // UDP only, no shared memory, whatever SWARM_TRANSPORT says: for observers (the orchestrator, test probes)
  // that may be killed without a chance to clean up, so they never own a /dev/shm segment.
  bool udp_only = false;
  // SO_RCVBUF of the participant's UDP sockets, 0 for the system default (net.core.rmem_default, 208 KB on Debian).
  // The kernel caps it at net.core.rmem_max. For the world, which takes every agent's command of a tick in one
  // burst on one socket: a datagram that does not fit is dropped and must be repaired.
  std::uint32_t receive_buffer_bytes = 0;
  // USER_DATA QoS this participant announces to every other one (a world: its run's token, docs/wire.md).
  std::string user_data;
  // Called on a Fast DDS thread for each participant discovered, changed or gone, from the first one on (the
  // listener is installed as the participant is created). Must not block.
  std::function<void(const ParticipantAnnouncement&)> on_participant;
};

// A run's token (docs/wire.md, "Whose readings an agent takes"): `swarm run` draws one per run, the world
// announces it in its participant's USER_DATA, and the run's agents take readings only from writers whose
// participant announces it.
// "0a1b...": 16 lowercase hex digits.
std::string format_run_token(std::uint64_t token);
// 1 to 16 hex digits (either case); nullopt otherwise.
std::optional<std::uint64_t> parse_run_token(const std::string& hex);
// The USER_DATA a world announces its run's token in: "swarm-world run=<16 hex digits>".
std::string world_user_data(std::uint64_t token);
// The token a participant's USER_DATA announces, if it is a world's announcement of one.
std::optional<std::uint64_t> run_token_from_user_data(const std::vector<std::uint8_t>& user_data);

// Domain id used when neither a command-line flag nor SWARM_DOMAIN says otherwise.
int default_domain();

// How world <-> agent samples travel, for every participant of a process (`swarm run --transport`, which sets
// SWARM_TRANSPORT for the whole run; docs/wire.md, "Participants"):
// - Udp (the default, SWARM_TRANSPORT unset or "udp"): UDPv4 only, data-sharing off on every writer and reader.
//   No process shares memory with another, so no process can hold a lock another one waits on: an agent frozen
//   (SIGSTOP), starved or killed at any moment costs its own robot and nothing else (docs/robustness.md).
// - DataSharing ("datasharing", or its old name "shm"): readings and commands through Fast DDS data-sharing
//   segments, UDPv4 for the rest. Faster per sample, but UNSAFE: Fast DDS 2.9 puts an interprocess mutex of each
//   reader into a segment the writer also locks, with a 1 s timeout thrown in threads nothing can catch, so a
//   peer frozen inside that critical section for more than 1 s aborts the world (or an agent). Opt-in only.
enum class Transport { Udp, DataSharing };

// The transport SWARM_TRANSPORT names; throws WireError for a value it does not know.
Transport transport_from_environment();
const char* to_string(Transport transport);
// "udp" -> Udp, "datasharing" or "shm" -> DataSharing; nullopt otherwise.
std::optional<Transport> transport_from_string(const std::string& name);

// SWARM_SHM_TRANSPORT=on gives DataSharing participants Fast DDS' built-in transports (shared memory and UDPv4)
// instead of UDPv4 alone (participant.cpp says why not), for comparison. Ignored under Udp.
bool shm_transport_from_environment();

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // The topic `name` of type PubSubType, created on first use.
  template <class PubSubType>
  dds::Topic* topic(const std::string& name) {
    dds::TypeSupport type(new PubSubType());
    return find_or_create_topic(name, type);
  }

  dds::DataWriter* create_writer(dds::Topic* topic, const dds::DataWriterQos& qos,
                                 dds::DataWriterListener* listener = nullptr);
  dds::DataReader* create_reader(dds::Topic* topic, const dds::DataReaderQos& qos,
                                 dds::DataReaderListener* listener);
  void delete_writer(dds::DataWriter* writer);
  void delete_reader(dds::DataReader* reader);

  dds::DomainParticipant* raw() const { return participant_; }

 private:
  class DiscoveryListener;
  dds::Topic* find_or_create_topic(const std::string& name, dds::TypeSupport& type);

  bool udp_only_ = false;
  std::unique_ptr<DiscoveryListener> discovery_listener_;  // outlives participant_ (deleted in the destructor)
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, dds::Topic*> topics_;
};

// A writer that counts its matched readers, and calls `on_matched` (on a Fast DDS thread) when that count changes.
template <class Msg, class PubSubType>
class Writer : private dds::DataWriterListener {
 public:
  Writer(Participant& participant, const std::string& topic_name, const dds::DataWriterQos& qos,
         std::function<void(int)> on_matched = {})
      : participant_(participant), on_matched_(std::move(on_matched)) {
    writer_ = participant.create_writer(participant.topic<PubSubType>(topic_name), qos, this);
  }
  ~Writer() override { participant_.delete_writer(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  bool write(const Msg& msg) { return writer_->write(const_cast<Msg*>(&msg)); }
  int matched() const { return matched_.load(); }
  // Waits, at most `timeout`, until every matched reader has acknowledged what was written (reliable writers).
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    const eprosima::fastrtps::Duration_t limit(std::chrono::duration<long double>(timeout).count());
    return writer_->wait_for_acknowledgments(limit) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

 private:
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& status) override {
    matched_ = status.current_count;
    if (on_matched_) on_matched_(status.current_count);
  }

  Participant& participant_;
  std::function<void(int)> on_matched_;
  dds::DataWriter* writer_ = nullptr;
  std::atomic<int> matched_{0};
};

// A reader that hands every valid sample to a callback (called on a Fast DDS thread) and reports matches
// and the liveliness of its writers.
template <class Msg, class PubSubType>
class Reader : private dds::DataReaderListener {
 public:
  using OnSample = std::function<void(const Msg&)>;
  using OnLiveliness = std::function<void(int alive_writers)>;
  // For a reader that judges each sample by its writer: the sample with its SampleInfo (sample_identity names
  // the writer), and each writer that stops being matched (its GUID as an instance handle).
  struct WriterAware {
    std::function<void(const Msg&, const dds::SampleInfo&)> on_sample;
    std::function<void(const dds::InstanceHandle_t& writer)> on_writer_left;
  };

  Reader(Participant& participant, const std::string& topic_name, const dds::DataReaderQos& qos,
         OnSample on_sample, OnLiveliness on_liveliness = {})
      : participant_(participant),
        on_sample_(std::move(on_sample)),
        on_liveliness_(std::move(on_liveliness)) {
    reader_ = participant.create_reader(participant.topic<PubSubType>(topic_name), qos, this);
  }
  Reader(Participant& participant, const std::string& topic_name, const dds::DataReaderQos& qos,
         WriterAware hooks)
      : participant_(participant), writer_aware_(std::move(hooks)) {
    reader_ = participant.create_reader(participant.topic<PubSubType>(topic_name), qos, this);
  }
  ~Reader() override { participant_.delete_reader(reader_); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  int matched() const { return matched_.load(); }

 private:
  // One listener thread per reader calls this, so the sample buffer is reused (no allocation per sample).
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (on_sample_) {
        on_sample_(sample_);
      } else if (writer_aware_.on_sample) {
        writer_aware_.on_sample(sample_, info);
      }
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& status) override {
    matched_ = status.current_count;
    if (status.current_count_change < 0 && writer_aware_.on_writer_left) {
      writer_aware_.on_writer_left(status.last_publication_handle);
    }
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& status) override {
    if (on_liveliness_) on_liveliness_(status.alive_count);
  }

  Participant& participant_;
  OnSample on_sample_;
  OnLiveliness on_liveliness_;
  WriterAware writer_aware_;
  Msg sample_;
  dds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
};

}  // namespace swarm::wire
