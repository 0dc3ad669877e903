#pragma once
// summary.json: what a run did, in the shape scripts depend on (docs/output.md): scenario, seed, mode, ticks,
// wall time, real-time factor, per-robot final pose and liveness, formation metrics, faults.
#include <nlohmann/json.hpp>

#include "orchestrator/timeline.hpp"
#include "orchestrator/trajectory.hpp"
#include "scenario/scenario.hpp"

namespace swarm::orchestrator {

// Formation metrics of the final logged tick, per formation group of the scenario (formation_specs in
// timeline.hpp): "spring_damper_line" robots -> line metrics against their d0; "eye_bot_circle" robots ->
// circle metrics about their centre and altitude, plus the angular speed over the last simulated second
// ("spring_damper_circle" the same without altitude); "spring_damper_lattice" -> lattice link metrics. Each
// entry adds the group's convergence over the whole run from `timeline` (convergence_time, its thresholds,
// and for lines band_entry_time, overshoot and rebound). Without a timeline, one is computed.
nlohmann::json formation_metrics(const scenario::Scenario& scenario, const Trajectories& trajectories);
nlohmann::json formation_metrics(const Trajectories& trajectories, const Timeline& timeline);

// summary.json's "arena": size, center and boxes (walls), for plots of the run without the scenario file.
nlohmann::json arena_json(const scenario::Scenario& scenario);

// summary.json's "foot_bot_contacts": contact distance, release margin, collisions (new contacts) and the
// most pairs touching at once, from the trajectories.
nlohmann::json contacts_json(const Timeline& timeline);

// Merges the world's own result (world_result.json) with the formation metrics and the processes' fates.
nlohmann::json make_summary(const scenario::Scenario& scenario, const nlohmann::json& world_result,
                            const Trajectories& trajectories, const nlohmann::json& processes);
nlohmann::json make_summary(const scenario::Scenario& scenario, const nlohmann::json& world_result,
                            const Trajectories& trajectories, const nlohmann::json& processes,
                            const Timeline& timeline);

// Merges each robot's agent report (`swarm_agent --report`, written as the agent exits; docs/output.md) into
// summary["robots"]: `readings_ignored` (the readings it dropped, not from its world) and `readings_ignored_by`
// (per reason). A report whose run_token is not `run_token` is from another run and skipped; a robot without
// one (its agent was killed, or never ran) gets null for both.
void merge_agent_reports(nlohmann::json& summary, const std::string& agents_dir, const std::string& run_token);

}  // namespace swarm::orchestrator
