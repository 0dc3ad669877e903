#include "robot_agent/node/readings_filter.hpp"

#include <algorithm>
#include <cstdio>

namespace swarm::agent {

std::string to_string(const WriterGuid& writer) {
  std::string out;
  char byte[4];
  for (std::size_t i = 0; i < writer.size(); ++i) {
    std::snprintf(byte, sizeof(byte), i + 1 < writer.size() && i != 11 ? "%02x." : "%02x", writer[i]);
    out += byte;
    if (i == 11) out += '|';
  }
  return out;
}

ReadingsFilter::ReadingsFilter(std::optional<std::uint64_t> token, Clock::duration silence)
    : token_(token), silence_(silence) {}

void ReadingsFilter::participant_announced(const GuidPrefix& participant, std::optional<std::uint64_t> token) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto at = std::lower_bound(token_holders_.begin(), token_holders_.end(), participant);
  const bool known = at != token_holders_.end() && *at == participant;
  const bool holds = token_ && token == token_;
  if (holds && !known) token_holders_.insert(at, participant);
  if (!holds && known) token_holders_.erase(at);  // a participant that changed its USER_DATA
}

void ReadingsFilter::participant_left(const GuidPrefix& participant) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto at = std::lower_bound(token_holders_.begin(), token_holders_.end(), participant);
  if (at != token_holders_.end() && *at == participant) token_holders_.erase(at);
  if (attached_ && prefix_of(*attached_) == participant) attached_.reset();
}

void ReadingsFilter::writer_left(const WriterGuid& writer) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (attached_ && *attached_ == writer) attached_.reset();
}

bool ReadingsFilter::announces_token(const GuidPrefix& participant) const {
  return std::binary_search(token_holders_.begin(), token_holders_.end(), participant);
}

ReadingsFilter::Verdict ReadingsFilter::judge(const WriterGuid& writer, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  Verdict verdict;
  if (token_ && !announces_token(prefix_of(writer))) {
    verdict.drop = ReadingDrop::WrongToken;
    ++counts_.wrong_token;
  } else if (attached_ && *attached_ != writer && now - last_taken_ <= silence_) {
    verdict.drop = ReadingDrop::NotAttached;
    ++counts_.not_attached;
  } else {
    verdict.attached = !attached_ || *attached_ != writer;
    attached_ = writer;
    last_taken_ = now;
    ++counts_.taken;
    return verdict;
  }
  const auto at = std::lower_bound(dropped_from_.begin(), dropped_from_.end(), writer);
  if (at == dropped_from_.end() || *at != writer) {
    dropped_from_.insert(at, writer);
    verdict.first_from_writer = true;
  }
  return verdict;
}

ReadingsFilter::Counts ReadingsFilter::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

}  // namespace swarm::agent
