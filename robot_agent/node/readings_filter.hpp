#pragma once
// Whose readings an agent takes (docs/wire.md): any participant may write on rt/<robot>/sensors, so the agent
// decides which writer it is attached to and drops the rest, counted by reason. Pure: no DDS in here, the agent
// node feeds it GUIDs from discovery and from each sample's SampleInfo.
#include <array>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace swarm::agent {

// A DDS participant's GUID prefix, and a writer's whole GUID (prefix, then its 4-byte entity id), in the byte
// order of Fast DDS' InstanceHandle_t.
using GuidPrefix = std::array<std::uint8_t, 12>;
using WriterGuid = std::array<std::uint8_t, 16>;

inline GuidPrefix prefix_of(const WriterGuid& writer) {
  GuidPrefix out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = writer[i];
  return out;
}

// "01.0f.a2...": a GUID as Fast DDS prints one, for logs.
std::string to_string(const WriterGuid& writer);

enum class ReadingDrop { None, WrongToken, NotAttached };

class ReadingsFilter {
 public:
  using Clock = std::chrono::steady_clock;

  // With a token, only writers of participants that announce it are eligible; without one (an agent started by
  // hand against a bridge), any writer is. Of the eligible ones, the agent is attached to one at a time: the
  // first it takes readings from, until that writer is gone (it left, or its participant did) or has been
  // silent for `silence` (the agent's world timeout); then the next eligible writer heard from.
  ReadingsFilter(std::optional<std::uint64_t> token, Clock::duration silence);

  // Discovery (a Fast DDS thread): a participant was discovered or changed its QoS, announcing `token` or none.
  void participant_announced(const GuidPrefix& participant, std::optional<std::uint64_t> token);
  // Discovery: the participant left or was dropped, and with it its writers.
  void participant_left(const GuidPrefix& participant);
  // The reader lost a matched writer.
  void writer_left(const WriterGuid& writer);

  struct Verdict {
    ReadingDrop drop = ReadingDrop::None;
    bool attached = false;       // taken, and the filter has just attached to this writer
    bool first_from_writer = false;  // dropped, and the first drop of this writer's readings
  };
  // The reader's thread, once per sample. No allocation, except the first time a writer's readings are dropped.
  Verdict judge(const WriterGuid& writer, Clock::time_point now);

  struct Counts {
    std::uint64_t taken = 0;
    std::uint64_t wrong_token = 0;
    std::uint64_t not_attached = 0;
    std::uint64_t ignored() const { return wrong_token + not_attached; }
  };
  Counts counts() const;
  const std::optional<std::uint64_t>& token() const { return token_; }

 private:
  bool announces_token(const GuidPrefix& participant) const;  // with mutex_ held

  const std::optional<std::uint64_t> token_;
  const Clock::duration silence_;
  mutable std::mutex mutex_;
  std::vector<GuidPrefix> token_holders_;  // sorted: participants that announce token_
  std::optional<WriterGuid> attached_;
  Clock::time_point last_taken_{};
  std::vector<WriterGuid> dropped_from_;   // writers whose readings were dropped at least once
  Counts counts_;
};

}  // namespace swarm::agent
