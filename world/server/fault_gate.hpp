#pragma once
// The lockstep fault gate's bookkeeping, pure (no DDS, no clock): which scheduled faults are due at a tick, and
// what each does to the world's view of its robot's agent. world_server.cpp moves it over DDS
// (idl/swarm_control.idl) and acts on it; tests/world/test_fault_gate.cpp pins it.
//
// A fault of simulated time t applies at tick k = scenario::fault_tick(t): before tick k's readings go out, the
// world waits at the gate until the orchestrator has applied every fault due at or before k. Then, in simulated
// time only, so that a rerun with the same seed is identical:
//   kill, stop: the agent is silent from k. The barrier does not wait for it, its last command holds, nothing is
//               written to it, and the robot is dead at k + ceil(liveliness_timeout * ticks_per_second).
//   cont:       a silent agent is revived at k: the barrier waits for its answer to tick k (bounded by the
//               start-up timeout), and the robot is alive again from k. A cont of an agent that is not silent
//               changes nothing.
//   restart:    the old agent is gone and a new one revived at k, silent or not: the robot's owner is released.
// A fault the orchestrator could not apply (a cont of an agent that is not running) changes nothing.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace swarm::world {

struct GateFault {
  std::uint32_t tick = 0;  // where it applies
  scenario::FaultAction action = scenario::FaultAction::Kill;
  std::size_t robot = 0;   // index in the world
  std::string robot_id;
};

// What a fault did to the world's view of its robot.
enum class GateEffect { None, Silenced, Revived, Restarted };

class FaultGateBook {
 public:
  FaultGateBook(const std::vector<scenario::FaultDef>& faults, int ticks_per_second,
                const std::vector<std::string>& robot_ids, double liveliness_timeout)
      : robots_(robot_ids.size()), dead_after_(scenario::fault_tick(liveliness_timeout, ticks_per_second)) {
    std::map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < robot_ids.size(); ++i) index[robot_ids[i]] = i;
    for (const scenario::FaultDef& f : faults) {
      const auto it = index.find(f.robot);
      if (it == index.end()) throw std::invalid_argument("fault on unknown robot '" + f.robot + "'");
      const std::uint64_t tick = scenario::fault_tick(f.time, ticks_per_second);
      // Past the last tick a world can reach: never due (no run is that long).
      if (tick >= std::numeric_limits<std::uint32_t>::max()) continue;
      schedule_.push_back({static_cast<std::uint32_t>(tick), f.action, it->second, f.robot});
    }
    // The scenario sorts faults by time, so their ticks are sorted too; kept stable for equal ticks.
  }

  // The faults due at `tick` that no earlier gate took: every one with fault tick <= `tick`, in schedule
  // order. Empty: no gate at this tick.
  std::vector<GateFault> due(std::uint32_t tick) const {
    std::vector<GateFault> out;
    for (std::size_t f = next_; f < schedule_.size() && schedule_[f].tick <= tick; ++f) out.push_back(schedule_[f]);
    return out;
  }

  // Applies the gate at `tick`: `ok[f]` says whether the orchestrator could apply due(tick)[f]. Returns the
  // effect of each, in the same order. Throws when `ok` does not match the due faults.
  std::vector<GateEffect> apply(std::uint32_t tick, const std::vector<bool>& ok) {
    const std::vector<GateFault> faults = due(tick);
    if (ok.size() != faults.size()) {
      throw std::runtime_error("the orchestrator answered the fault gate of tick " + std::to_string(tick) + " for " +
                               std::to_string(ok.size()) + " faults; the world's schedule has " +
                               std::to_string(faults.size()) + " due");
    }
    std::vector<GateEffect> effects;
    for (std::size_t f = 0; f < faults.size(); ++f) effects.push_back(ok[f] ? apply_one(tick, faults[f]) : GateEffect::None);
    next_ += faults.size();
    return effects;
  }

  std::size_t applied() const { return next_; }
  std::size_t size() const { return schedule_.size(); }

  // Killed or stopped by the schedule and not revived since.
  bool silent(std::size_t robot) const { return robots_.at(robot).silent; }
  // Silent long enough to be dead at `tick` (the liveliness timeout in simulated time).
  bool dead_by(std::size_t robot, std::uint32_t tick) const {
    const Robot& r = robots_.at(robot);
    return r.silent && static_cast<std::uint64_t>(tick) >= r.since + dead_after_;
  }
  std::uint64_t dead_after_ticks() const { return dead_after_; }
  // Revived at a gate and not yet answered: the barrier waits for it, bounded by the start-up timeout.
  bool reviving(std::size_t robot) const { return robots_.at(robot).reviving; }
  void answered(std::size_t robot) { robots_.at(robot).reviving = false; }

 private:
  struct Robot {
    bool silent = false;
    std::uint64_t since = 0;
    bool reviving = false;
  };

  GateEffect apply_one(std::uint32_t tick, const GateFault& fault) {
    Robot& r = robots_.at(fault.robot);
    switch (fault.action) {
      case scenario::FaultAction::Kill:
      case scenario::FaultAction::Stop:
        r.reviving = false;
        if (r.silent) return GateEffect::None;  // stop then kill: silent since the stop
        r.silent = true;
        r.since = tick;
        return GateEffect::Silenced;
      case scenario::FaultAction::Continue:
        if (!r.silent) return GateEffect::None;
        r.silent = false;
        r.reviving = true;
        return GateEffect::Revived;
      case scenario::FaultAction::Restart:
        r.silent = false;
        r.reviving = true;
        return GateEffect::Restarted;
    }
    return GateEffect::None;
  }

  std::vector<GateFault> schedule_;
  std::size_t next_ = 0;  // schedule_[next_] is the first fault no gate took yet
  std::vector<Robot> robots_;
  std::uint64_t dead_after_;
};

}  // namespace swarm::world
