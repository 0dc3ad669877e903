#pragma once
// Formation metrics over time, from the trajectories (poses.csv) alone: per formation group, per sample, the
// error metrics of orchestrator/metrics.hpp; from those, when each group converged (docs/output.md has the
// definitions and the metrics.csv format). Pure: no processes, no DDS; the scenario only says who is in
// which group.
#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "orchestrator/trajectory.hpp"
#include "scenario/scenario.hpp"

namespace swarm::orchestrator {

enum class FormationKind { Line, Circle, Lattice, Leader };
const char* to_string(FormationKind kind);  // "line", "circle", "lattice", "leader"

// One formation group: the robots driven by one controller definition, and what they should form.
struct FormationSpec {
  std::string group;                 // the controller definition's id, e.g. "sdl"
  std::string controller;            // its registered name, e.g. "spring_damper_line"
  FormationKind kind = FormationKind::Line;
  std::vector<std::string> robots;   // in scenario order
  double d0 = 1;                     // m, line and lattice rest length
  Eigen::Vector2d center{0, 0};      // circle
  double radius = 0;                 // m, circle target; 0 = none (no radius_error metric)
  std::optional<double> altitude;    // m, circle target altitude; none for a foot-bot circle
  std::string leader;                // leader following: the leader's robot id; empty = none in the group
};

// The groups of a scenario: "spring_damper_line" -> line, "eye_bot_circle" and "spring_damper_circle" ->
// circle (the latter without altitude), "spring_damper_lattice" -> lattice, "spring_damper_leader" -> leader
// (the leader is the group's robot whose id ends in the controller's leader_id). Other controllers form nothing
// to measure. Parameters are resolved through the controller registry (defaults for missing ones).
std::vector<FormationSpec> formation_specs(const scenario::Scenario& scenario);

// Convergence bands, docs/output.md. A sample is "in band" when every metric of its group is below its
// threshold.
struct Thresholds {
  double line_rms_distance = 0.05;      // m
  double line_spacing_error = 0.10;     // fraction of d0
  double circle_radius_spread = 0.05;   // fraction of the mean radius
  // |mean radius - target radius| / target radius. Not among the thesis' criteria, but without it eye-bots
  // that take off as a perfect square 0.5 m from the centre are "converged" before they move out to 1.5 m.
  double circle_radius_error = 0.05;
  double circle_gap_error_deg = 10.0;   // deg
  double circle_altitude_error = 0.10;  // m
  double lattice_link_error = 0.10;     // mean, fraction of d0
  // Fraction of robots with fewer than two links. Not among the brief's criteria, but the mean link error
  // alone is small as soon as a few robots pair up, long before there is a lattice. 0.05: every robot of a
  // swarm of up to 20, all but 5% of a bigger one.
  double lattice_loose_fraction = 0.05;
  // Leader following: the worst of the followers' links (to their nearest and second-nearest robot), as the
  // closed-loop test of the controller judges it, and no follower cut off from the leader.
  double leader_link_error = 0.10;         // max, fraction of d0
  double leader_detached_fraction = 0.05;  // of the followers
};
Thresholds default_thresholds();

// metric name -> threshold, for the metrics of `spec` that decide convergence.
std::map<std::string, double> band_of(const FormationSpec& spec, const Thresholds& thresholds);

struct TimelineOptions {
  // Samples are logged ticks no closer than this in simulated time (the first and last logged ticks are
  // always samples). 0 samples every logged tick. Contacts are checked at every logged tick regardless.
  double sample_interval = 0.1;        // s
  double contact_distance = 2 * 0.085; // m, two foot-bot radii: centres closer than this touch
  // A contact ends only when the centres are this much farther apart than contact_distance, so resting
  // bodies jittering around contact_distance count once.
  double contact_release = 0.01;       // m
  Thresholds thresholds = default_thresholds();
};

// One group's metrics over time. Samples at which fewer than two of its robots are alive have no value
// (NaN) and are out of band.
struct GroupTimeline {
  FormationSpec spec;
  std::vector<double> times;
  std::vector<std::uint32_t> ticks;
  std::map<std::string, std::vector<double>> series;  // metric -> one value per sample
  std::map<std::string, double> band;                 // metric -> threshold (band_of)
};

// Foot-bots touching each other, over every logged tick.
struct ContactTimeline {
  std::vector<double> times;            // the samples of the timeline
  std::vector<std::uint32_t> ticks;
  std::vector<double> contacts;         // pairs in contact at the sample
  std::vector<double> collisions;       // new contacts since the start, up to and including the sample
  std::size_t total_collisions = 0;     // over every logged tick, including those between samples
  std::size_t max_simultaneous = 0;
};

struct Timeline {
  std::vector<GroupTimeline> groups;
  std::optional<ContactTimeline> contacts;  // when the trajectories hold at least two foot-bots
  TimelineOptions options;
};

Timeline compute_timeline(const std::vector<FormationSpec>& specs, const Trajectories& trajectories,
                          const TimelineOptions& options = {});

// Convergence of one group (docs/output.md).
struct Convergence {
  // The first sample time after which every sample, to the end, is in band; none if the last one is not.
  std::optional<double> time;
  // Line only: the first sample time with max_spacing_error under its threshold; the largest
  // max_spacing_error from then on (overshoot: the spacing's worst error once it had reached the band; at
  // least the value at entry, just under the threshold, when the error only falls); and the largest rise of
  // max_spacing_error above its lowest value so far, from entry on (rebound: 0 when the error only falls,
  // the swing back after the spacing passed d0 when it oscillates).
  std::optional<double> band_entry_time;
  std::optional<double> overshoot;
  std::optional<double> rebound;
};
Convergence convergence(const GroupTimeline& group);

// metrics.csv, long format: `time,tick,group,metric,value`, one row per sample per group per metric with a
// value, groups in timeline order, contact rows under group "foot-bots".
void write_metrics_csv(const Timeline& timeline, const std::string& path);

}  // namespace swarm::orchestrator
