#pragma once
// One direction of one robot's link between its agent and the world, impaired as the scenario says
// (<cosimulation><network><link>): the world server's side of network impairment. A pure unit (no DDS): the
// server offers every message to it and hands on what it gives back (docs/robustness.md, "network impairment").
//
// The clock depends on the time mode:
//   realtime: wall seconds; latency, jitter and the bandwidth cap are what the scenario says.
//   lockstep: ticks, fractional (a delay of d seconds is d / tick_period ticks, the bandwidth cap is bytes per
//             tick), so a run depends on the seed only, never on how fast the machine is. The server turns the
//             fractional arrival times into whole ticks as realtime would see them (docs/robustness.md).
// An unimpaired link is a pass-through that only counts.
#include <cstdint>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "world/server/impairment.hpp"

namespace swarm::world {

enum class LinkDirection { Sensors, Commands };  // world -> agent, agent -> world
inline const char* to_string(LinkDirection d) { return d == LinkDirection::Sensors ? "sensors" : "commands"; }

// The seed of one link: the scenario seed, the robot id and the direction, mixed (splitmix64), so that links
// draw independent streams and adding a robot never changes another robot's draws.
inline std::uint64_t link_seed(std::uint64_t scenario_seed, const std::string& robot_id, LinkDirection direction) {
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a of the id
  for (unsigned char c : robot_id) hash = (hash ^ c) * 1099511628211ULL;
  std::uint64_t z = scenario_seed ^ hash ^ (direction == LinkDirection::Sensors ? 0x5e5e5e5eULL : 0xc0c0c0c0ULL);
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// What a link did over a run, in seconds whatever its clock.
struct LinkReport {
  scenario::LinkImpairmentDef params;
  ImpairmentStats stats;       // added_delay in seconds
  std::uint64_t superseded = 0;  // handed out together with a newer message and overwritten by it (lockstep)
  std::size_t queued = 0;      // still in flight when the report was taken
  double mean_added_delay() const {
    return stats.delivered > 0 ? stats.added_delay / static_cast<double>(stats.delivered) : 0.0;
  }
};

template <class T>
class NetworkLink {
 public:
  NetworkLink(const scenario::LinkImpairmentDef& def, std::uint64_t seed, scenario::TimeMode mode,
              double tick_period)
      : def_(def),
        seconds_per_unit_(mode == scenario::TimeMode::Lockstep ? tick_period : 1.0),
        line_(clock_params(def, mode, tick_period), seed) {}

  bool impaired() const { return def_.active(); }

  // An unimpaired link only counts: the caller sends the message on itself.
  void pass() { ++passed_; }
  // Offers `message` (of `bytes` on the wire) at `now`, on the link's clock, to an impaired link. False when it
  // is lost; otherwise take_due() hands it out when it is due (at once if it is due already).
  bool offer(double now, T message, std::size_t bytes) { return line_.push(now, std::move(message), bytes); }

  // Appends the messages due by `now` to `out`, in delivery order (and their due times to `due_times`).
  void take_due(double now, std::vector<T>& out, std::vector<double>* due_times = nullptr) {
    line_.pop_due(now, out, due_times);
  }
  // When the next queued message is due, on the link's clock (+inf-like when none is).
  double next_due() const { return line_.next_due(); }
  void note_superseded(std::uint64_t n) { superseded_ += n; }

  LinkReport report() const {
    LinkReport r;
    r.params = def_;
    r.stats = line_.stats();
    r.stats.sent += passed_;
    r.stats.delivered += passed_;
    r.stats.added_delay *= seconds_per_unit_;
    r.superseded = superseded_;
    r.queued = line_.queued();
    return r;
  }

  // The scenario's parameters on the link's clock.
  static ImpairmentParams clock_params(const scenario::LinkImpairmentDef& def, scenario::TimeMode mode,
                                       double tick_period) {
    ImpairmentParams p;
    p.loss = def.loss;
    p.reorder = def.reorder;
    if (mode == scenario::TimeMode::Realtime) {
      p.latency = def.latency;
      p.jitter = def.jitter;
      p.bandwidth = def.bandwidth;
      return p;
    }
    p.latency = def.latency / tick_period;
    p.jitter = def.jitter / tick_period;
    p.bandwidth = def.bandwidth * tick_period;
    return p;
  }

 private:
  scenario::LinkImpairmentDef def_;
  double seconds_per_unit_;
  DelayLine<T> line_;
  std::uint64_t passed_ = 0;
  std::uint64_t superseded_ = 0;
};

}  // namespace swarm::world
