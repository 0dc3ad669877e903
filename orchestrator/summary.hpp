#pragma once
// summary.json: what a run did, in the shape scripts depend on (docs/output.md): scenario, seed, mode, ticks,
// wall time, real-time factor, per-robot final pose and liveness, formation metrics, faults.
#include <nlohmann/json.hpp>

#include "orchestrator/trajectory.hpp"
#include "scenario/scenario.hpp"

namespace swarm::orchestrator {

// Formation metrics of the final logged tick, per formation controller used in the scenario:
// "spring_damper_line" robots -> line metrics against their d0; "eye_bot_circle" robots -> circle metrics
// about their centre and altitude, plus the angular speed over the last simulated second.
nlohmann::json formation_metrics(const scenario::Scenario& scenario, const Trajectories& trajectories);

// Merges the world's own result (world_result.json) with the formation metrics and the processes' fates.
nlohmann::json make_summary(const scenario::Scenario& scenario, const nlohmann::json& world_result,
                            const Trajectories& trajectories, const nlohmann::json& processes);

}  // namespace swarm::orchestrator
