#pragma once
// Network impairment, injected inside the world process (the kernel here has no netem): every robot's
// sensor stream (world -> agent) and command stream (agent -> world) passes through its own delay line with
// latency + jitter, loss, a bandwidth cap and reordering, all seeded. Range-and-bearing loss stays the
// medium's job; this is the transport between processes.
//
// Time is whatever clock the caller uses: wall seconds in realtime mode, simulated seconds in lockstep.
#include <cstdint>
#include <deque>
#include <random>
#include <vector>

namespace swarm::world {

struct ImpairmentParams {
  double latency = 0;    // s, fixed one-way delay
  double jitter = 0;     // s, uniform extra delay in [0, jitter]
  double loss = 0;       // probability a message is dropped, [0, 1]
  double bandwidth = 0;  // bytes per second, 0 = unlimited; messages queue behind each other
  double reorder = 0;    // probability a message skips the queue: it ignores the FIFO order that the bandwidth
                         // cap and jitter would otherwise keep, and may arrive before earlier ones

  bool active() const { return latency > 0 || jitter > 0 || loss > 0 || bandwidth > 0 || reorder > 0; }
};

struct ImpairmentStats {
  std::uint64_t sent = 0;       // offered to the line
  std::uint64_t delivered = 0;  // handed out by pop_due
  std::uint64_t dropped = 0;
  std::uint64_t delayed = 0;    // delivered later than offered (latency, jitter or queueing)
  std::uint64_t reordered = 0;  // delivered before a message offered earlier
  double added_delay = 0;       // sum over delivered messages of (due time - time offered)
};

// A FIFO delay line for messages of type T.
template <class T>
class DelayLine {
 public:
  DelayLine(const ImpairmentParams& params, std::uint64_t seed) : params_(params), rng_(seed) {}

  // Offers `message` of `bytes` at time `now`. Returns false if it was dropped.
  bool push(double now, T message, std::size_t bytes) {
    ++stats_.sent;
    if (params_.loss > 0 && uniform() < params_.loss) {
      ++stats_.dropped;
      return false;
    }
    double due = now + params_.latency + (params_.jitter > 0 ? params_.jitter * uniform() : 0.0);
    const bool skips = params_.reorder > 0 && uniform() < params_.reorder;
    if (params_.bandwidth > 0) {
      // The link serialises: this message starts when the previous one finished.
      const double start = std::max(now, link_free_at_);
      link_free_at_ = start + static_cast<double>(bytes) / params_.bandwidth;
      due = std::max(due, link_free_at_ + params_.latency);
    }
    if (!skips && !queue_.empty()) due = std::max(due, queue_.back().due);  // FIFO unless it skips
    Entry entry{due, now, sequence_++, std::move(message)};
    // Keep the queue sorted by due time (stable for equal times).
    auto it = queue_.end();
    while (it != queue_.begin() && std::prev(it)->due > due) --it;
    if (it != queue_.end()) ++stats_.reordered;
    queue_.insert(it, std::move(entry));
    return true;
  }

  // Appends every message due by `now` to `out`, in delivery order, and their due times to `due_times` if given.
  void pop_due(double now, std::vector<T>& out, std::vector<double>* due_times = nullptr) {
    while (!queue_.empty() && queue_.front().due <= now) {
      if (queue_.front().due > queue_.front().offered) ++stats_.delayed;
      ++stats_.delivered;
      stats_.added_delay += queue_.front().due - queue_.front().offered;
      if (due_times != nullptr) due_times->push_back(queue_.front().due);
      out.push_back(std::move(queue_.front().message));
      queue_.pop_front();
    }
  }

  // When the next message is due, or +inf.
  double next_due() const { return queue_.empty() ? 1e300 : queue_.front().due; }
  std::size_t queued() const { return queue_.size(); }
  const ImpairmentStats& stats() const { return stats_; }
  const ImpairmentParams& params() const { return params_; }

 private:
  struct Entry {
    double due;
    double offered;
    std::uint64_t sequence;
    T message;
  };
  // [0, 1) from the top 53 bits: the same stream on every standard library.
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

  ImpairmentParams params_;
  std::mt19937_64 rng_;
  std::deque<Entry> queue_;
  double link_free_at_ = 0;
  std::uint64_t sequence_ = 0;
  ImpairmentStats stats_;
};

}  // namespace swarm::world
