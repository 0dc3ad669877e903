#include "orchestrator/timeline.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>

#include "orchestrator/metrics.hpp"
#include "robot_agent/control_interface/controller.hpp"
#include "robot_agent/controllers/rab_protocol.hpp"

namespace swarm::orchestrator {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / M_PI;

double param_or(const std::map<std::string, double>& params, const char* name, double fallback) {
  const auto it = params.find(name);
  return it == params.end() ? fallback : it->second;
}

// The row of each robot at each logged tick (nullptr where the log has none), aligned to t.ticks.
std::map<std::string, std::vector<const PoseRow*>> align_rows(const Trajectories& t) {
  std::map<std::string, std::vector<const PoseRow*>> out;
  for (const auto& [id, rows] : t.by_robot) {
    std::vector<const PoseRow*> aligned(t.ticks.size(), nullptr);
    std::size_t cursor = 0;
    for (std::size_t i = 0; i < t.ticks.size(); ++i) {
      while (cursor < rows.size() && rows[cursor].tick < t.ticks[i]) ++cursor;
      if (cursor < rows.size() && rows[cursor].tick == t.ticks[i]) aligned[i] = &rows[cursor];
    }
    out.emplace(id, std::move(aligned));
  }
  return out;
}

// Logged-tick indices that become samples: the first, then each one at least `interval` after the previous
// sample, and the last.
std::vector<std::size_t> sample_indices(const std::vector<double>& times, double interval) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const bool last = i + 1 == times.size();
    // Half a microsecond of slack: logged times are printed with finite precision.
    if (out.empty() || last || times[i] >= times[out.back()] + interval - 5e-7) out.push_back(i);
  }
  return out;
}

bool in_band(const GroupTimeline& group, std::size_t sample) {
  for (const auto& [metric, threshold] : group.band) {
    const double v = group.series.at(metric)[sample];
    if (!(v < threshold)) return false;  // NaN (too few robots alive) is out of band too
  }
  return !group.band.empty();
}

// `leader`: the leader's index in `points` (leader groups), none when it is dead or absent.
void measure(const FormationSpec& spec, const std::vector<Eigen::Vector3d>& points,
             std::optional<std::size_t> leader, std::map<std::string, double>& values) {
  values["robots"] = static_cast<double>(points.size());
  if (points.size() < 2) return;
  std::vector<Eigen::Vector2d> flat;
  flat.reserve(points.size());
  for (const auto& p : points) flat.push_back(p.head<2>());
  switch (spec.kind) {
    case FormationKind::Line: {
      const LineMetrics m = line_metrics(flat, spec.d0);
      values["rms_distance"] = m.rms_distance;
      values["max_spacing_error"] = m.max_spacing_error;
      values["mean_spacing"] = m.mean_spacing;
      break;
    }
    case FormationKind::Circle: {
      const CircleMetrics m = circle_metrics(points, spec.center, spec.altitude.value_or(0.0));
      values["mean_radius"] = m.mean_radius;
      if (spec.radius > 0) values["radius_error"] = std::abs(m.mean_radius - spec.radius) / spec.radius;
      values["radius_spread"] = m.radius_spread;
      values["max_gap_error_deg"] = m.max_gap_error * kRadToDeg;
      if (spec.altitude) {
        values["mean_altitude"] = m.mean_altitude;
        values["max_altitude_error"] = m.max_altitude_error;
      }
      break;
    }
    case FormationKind::Lattice: {
      const LatticeMetrics m = lattice_metrics(flat, spec.d0);
      values["links"] = static_cast<double>(m.links);
      values["link_error"] = m.mean_link_error;
      values["max_link_error"] = m.max_link_error;
      values["well_linked_fraction"] = m.well_linked_fraction;
      values["loose_fraction"] = 1.0 - m.well_linked_fraction;
      break;
    }
    case FormationKind::Leader: {
      const LeaderMetrics m = leader_metrics(flat, leader, spec.d0);
      values["link_error"] = m.mean_link_error;
      values["max_link_error"] = m.max_link_error;
      values["detached_fraction"] = m.detached_fraction;
      break;
    }
  }
}

// The metric names a group of `spec`'s kind reports, so every series has one value per sample.
std::vector<std::string> metric_names(const FormationSpec& spec) {
  switch (spec.kind) {
    case FormationKind::Line:
      return {"robots", "rms_distance", "max_spacing_error", "mean_spacing"};
    case FormationKind::Circle: {
      std::vector<std::string> names = {"robots", "mean_radius"};
      if (spec.radius > 0) names.push_back("radius_error");
      names.insert(names.end(), {"radius_spread", "max_gap_error_deg"});
      if (spec.altitude) names.insert(names.end(), {"mean_altitude", "max_altitude_error"});
      return names;
    }
    case FormationKind::Lattice:
      return {"robots", "links", "link_error", "max_link_error", "well_linked_fraction", "loose_fraction"};
    case FormationKind::Leader:
      return {"robots", "link_error", "max_link_error", "detached_fraction"};
  }
  return {};
}

std::string format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", v);
  return buffer;
}

}  // namespace

const char* to_string(FormationKind kind) {
  switch (kind) {
    case FormationKind::Line: return "line";
    case FormationKind::Circle: return "circle";
    case FormationKind::Lattice: return "lattice";
    case FormationKind::Leader: return "leader";
  }
  return "?";
}

Thresholds default_thresholds() { return Thresholds{}; }

std::map<std::string, double> band_of(const FormationSpec& spec, const Thresholds& thresholds) {
  switch (spec.kind) {
    case FormationKind::Line:
      return {{"rms_distance", thresholds.line_rms_distance}, {"max_spacing_error", thresholds.line_spacing_error}};
    case FormationKind::Circle: {
      std::map<std::string, double> band = {{"radius_spread", thresholds.circle_radius_spread},
                                            {"max_gap_error_deg", thresholds.circle_gap_error_deg}};
      if (spec.radius > 0) band["radius_error"] = thresholds.circle_radius_error;
      if (spec.altitude) band["max_altitude_error"] = thresholds.circle_altitude_error;
      return band;
    }
    case FormationKind::Lattice:
      return {{"link_error", thresholds.lattice_link_error}, {"loose_fraction", thresholds.lattice_loose_fraction}};
    case FormationKind::Leader:
      return {{"max_link_error", thresholds.leader_link_error},
              {"detached_fraction", thresholds.leader_detached_fraction}};
  }
  return {};
}

std::vector<FormationSpec> formation_specs(const scenario::Scenario& scenario) {
  std::vector<FormationSpec> specs;
  for (const auto& def : scenario.controllers) {
    FormationSpec spec;
    spec.group = def.id;
    spec.controller = def.name;
    if (def.name == "spring_damper_line") {
      spec.kind = FormationKind::Line;
    } else if (def.name == "eye_bot_circle" || def.name == "spring_damper_circle") {
      spec.kind = FormationKind::Circle;
    } else if (def.name == "spring_damper_lattice") {
      spec.kind = FormationKind::Lattice;
    } else if (def.name == "spring_damper_leader") {
      spec.kind = FormationKind::Leader;
    } else {
      continue;
    }
    std::map<std::string, double> params;
    if (const agent::ControllerInfo* info = agent::find_controller(def.name)) {
      params = agent::resolve_params(*info, def.params);
    }
    spec.d0 = param_or(params, "d0", 1.0);
    spec.center = {param_or(params, "centre_x", 0.0), param_or(params, "centre_y", 0.0)};
    spec.radius = param_or(params, "radius", 0.0);
    if (def.name == "eye_bot_circle") spec.altitude = param_or(params, "altitude", 0.0);
    for (const auto& robot : scenario.robots) {
      if (robot.controller == def.id) spec.robots.push_back(robot.id);
    }
    if (spec.kind == FormationKind::Leader) {
      const int leader_index = static_cast<int>(std::lround(param_or(params, "leader_id", 0.0)));
      for (const auto& id : spec.robots) {
        try {
          if (agent::rab::robot_index(id) == leader_index) spec.leader = id;
        } catch (const agent::ParameterError&) {
          // An id without an index cannot be the leader (its agent refuses to start anyway).
        }
      }
    }
    specs.push_back(std::move(spec));
  }
  return specs;
}

Timeline compute_timeline(const std::vector<FormationSpec>& specs, const Trajectories& trajectories,
                          const TimelineOptions& options) {
  Timeline timeline;
  timeline.options = options;
  const auto rows = align_rows(trajectories);
  const std::vector<std::size_t> samples = sample_indices(trajectories.times, options.sample_interval);

  for (const FormationSpec& spec : specs) {
    GroupTimeline group;
    group.spec = spec;
    group.band = band_of(spec, options.thresholds);
    for (const auto& name : metric_names(spec)) group.series[name].reserve(samples.size());
    for (std::size_t i : samples) {
      std::vector<Eigen::Vector3d> points;
      std::optional<std::size_t> leader;
      for (const auto& id : spec.robots) {
        const auto it = rows.find(id);
        if (it == rows.end() || it->second[i] == nullptr || !it->second[i]->alive) continue;
        const PoseRow& p = *it->second[i];
        if (!spec.leader.empty() && id == spec.leader) leader = points.size();
        points.emplace_back(p.x, p.y, p.z);
      }
      std::map<std::string, double> values;
      measure(spec, points, leader, values);
      group.times.push_back(trajectories.times[i]);
      group.ticks.push_back(trajectories.ticks[i]);
      for (auto& [name, series] : group.series) {
        const auto v = values.find(name);
        series.push_back(v == values.end() ? kNaN : v->second);
      }
    }
    timeline.groups.push_back(std::move(group));
  }

  // Foot-bot contacts, at every logged tick so that none is missed between samples.
  std::vector<std::string> foot_bots;
  for (const auto& [id, robot_rows] : trajectories.by_robot) {
    if (!robot_rows.empty() && robot_rows.front().kind == "foot-bot") foot_bots.push_back(id);
  }
  if (foot_bots.size() >= 2 && options.contact_distance > 0) {
    ContactTimeline contacts;
    std::set<std::pair<std::size_t, std::size_t>> active;  // indices into foot_bots
    std::size_t next_sample = 0;
    for (std::size_t i = 0; i < trajectories.ticks.size(); ++i) {
      std::vector<Eigen::Vector2d> points;
      std::vector<std::size_t> who;
      for (std::size_t r = 0; r < foot_bots.size(); ++r) {
        const PoseRow* p = rows.at(foot_bots[r])[i];
        if (p == nullptr || !p->alive) continue;
        points.emplace_back(p->x, p->y);
        who.push_back(r);
      }
      std::set<std::pair<std::size_t, std::size_t>> now;
      if (points.size() >= 2) {
        for (const auto& [a, b] : close_pairs(points, options.contact_distance + options.contact_release)) {
          const std::pair<std::size_t, std::size_t> pair(who[a], who[b]);
          const double d = (points[a] - points[b]).norm();
          if (d < options.contact_distance) {
            if (!active.count(pair)) ++contacts.total_collisions;
            now.insert(pair);
          } else if (active.count(pair)) {
            now.insert(pair);  // still touching, within the release margin
          }
        }
      }
      active = std::move(now);
      contacts.max_simultaneous = std::max(contacts.max_simultaneous, active.size());
      if (next_sample < samples.size() && samples[next_sample] == i) {
        contacts.times.push_back(trajectories.times[i]);
        contacts.ticks.push_back(trajectories.ticks[i]);
        contacts.contacts.push_back(static_cast<double>(active.size()));
        contacts.collisions.push_back(static_cast<double>(contacts.total_collisions));
        ++next_sample;
      }
    }
    timeline.contacts = std::move(contacts);
  }
  return timeline;
}

Convergence convergence(const GroupTimeline& group) {
  Convergence c;
  const std::size_t n = group.times.size();
  // Walk back from the end while in band.
  std::size_t first = n;
  while (first > 0 && in_band(group, first - 1)) --first;
  if (first < n) c.time = group.times[first];

  if (group.spec.kind == FormationKind::Line) {
    const auto& spacing = group.series.at("max_spacing_error");
    const double threshold = group.band.at("max_spacing_error");
    for (std::size_t i = 0; i < n; ++i) {
      if (!(spacing[i] < threshold)) continue;
      c.band_entry_time = group.times[i];
      double worst = spacing[i], lowest = spacing[i], rebound = 0;
      for (std::size_t j = i; j < n; ++j) {
        if (!std::isfinite(spacing[j])) continue;
        worst = std::max(worst, spacing[j]);
        lowest = std::min(lowest, spacing[j]);
        rebound = std::max(rebound, spacing[j] - lowest);
      }
      c.overshoot = worst;
      c.rebound = rebound;
      break;
    }
  }
  return c;
}

void write_metrics_csv(const Timeline& timeline, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "time,tick,group,metric,value\n";
  for (const GroupTimeline& group : timeline.groups) {
    for (std::size_t i = 0; i < group.times.size(); ++i) {
      const std::string prefix = format(group.times[i]) + "," + std::to_string(group.ticks[i]) + "," + group.spec.group + ",";
      for (const auto& name : metric_names(group.spec)) {
        const double v = group.series.at(name)[i];
        if (std::isfinite(v)) out << prefix << name << "," << format(v) << "\n";
      }
    }
  }
  if (timeline.contacts) {
    const ContactTimeline& c = *timeline.contacts;
    for (std::size_t i = 0; i < c.times.size(); ++i) {
      const std::string prefix = format(c.times[i]) + "," + std::to_string(c.ticks[i]) + ",foot-bots,";
      out << prefix << "contacts," << format(c.contacts[i]) << "\n";
      out << prefix << "collisions," << format(c.collisions[i]) << "\n";
    }
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace swarm::orchestrator
