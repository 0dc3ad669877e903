#include "orchestrator/summary.hpp"

#include <fstream>

#include <cmath>
#include <optional>

#include "orchestrator/metrics.hpp"

namespace swarm::orchestrator {
namespace {

// Positions of `ids` at logged row `row` (negative counts from the end), alive robots only.
std::vector<Eigen::Vector3d> positions(const Trajectories& t, const std::vector<std::string>& ids, long row) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& id : ids) {
    auto it = t.by_robot.find(id);
    if (it == t.by_robot.end() || it->second.empty()) continue;
    const auto& rows = it->second;
    const long index = row < 0 ? static_cast<long>(rows.size()) + row : row;
    if (index < 0 || index >= static_cast<long>(rows.size())) continue;
    if (!rows[static_cast<std::size_t>(index)].alive) continue;
    const PoseRow& p = rows[static_cast<std::size_t>(index)];
    out.emplace_back(p.x, p.y, p.z);
  }
  return out;
}

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// Convergence over the run (timeline.hpp): when the group entered its band for good, and the band itself.
void add_convergence(nlohmann::json& entry, const GroupTimeline& group) {
  const Convergence c = convergence(group);
  entry["convergence_time"] = optional_number(c.time);
  entry["convergence_thresholds"] = group.band;
  if (group.spec.kind == FormationKind::Line) {
    entry["band_entry_time"] = optional_number(c.band_entry_time);
    entry["overshoot"] = optional_number(c.overshoot);
    entry["rebound"] = optional_number(c.rebound);
  }
}

}  // namespace

nlohmann::json formation_metrics(const scenario::Scenario& scenario, const Trajectories& trajectories) {
  return formation_metrics(trajectories, compute_timeline(formation_specs(scenario), trajectories));
}

nlohmann::json formation_metrics(const Trajectories& trajectories, const Timeline& timeline) {
  nlohmann::json out = nlohmann::json::object();
  if (trajectories.ticks.empty()) return out;
  for (const GroupTimeline& group : timeline.groups) {
    const FormationSpec& spec = group.spec;
    const std::vector<Eigen::Vector3d> final_positions = positions(trajectories, spec.robots, -1);
    if (final_positions.size() < 2) continue;
    nlohmann::json entry;
    if (spec.kind == FormationKind::Line) {
      std::vector<Eigen::Vector2d> flat;
      for (const auto& p : final_positions) flat.push_back(p.head<2>());
      const LineMetrics m = line_metrics(flat, spec.d0);
      entry = {{"formation", "line"},
               {"robots", m.robots},
               {"d0", spec.d0},
               {"rms_distance_to_line", m.rms_distance},
               {"mean_spacing", m.mean_spacing},
               {"max_spacing_error", m.max_spacing_error}};
    } else if (spec.kind == FormationKind::Circle) {
      const CircleMetrics m = circle_metrics(final_positions, spec.center, spec.altitude.value_or(0.0));
      entry = {{"formation", "circle"},
               {"robots", m.robots},
               {"target_radius", spec.radius},
               {"mean_radius", m.mean_radius},
               {"radius_spread", m.radius_spread},
               {"max_angular_gap_error_deg", m.max_gap_error * 180.0 / M_PI}};
      if (spec.altitude) {
        entry["target_altitude"] = *spec.altitude;
        entry["mean_altitude"] = m.mean_altitude;
        entry["max_altitude_error"] = m.max_altitude_error;
      }
      // Orbit speed over the last simulated second (or what the log has).
      const std::size_t rows = trajectories.ticks.size();
      std::size_t back = 1;
      while (back + 1 < rows && trajectories.times[rows - 1] - trajectories.times[rows - 1 - back] < 1.0) ++back;
      if (rows > back) {
        const auto before = positions(trajectories, spec.robots, -1 - static_cast<long>(back));
        const double dt = trajectories.times[rows - 1] - trajectories.times[rows - 1 - back];
        if (before.size() == final_positions.size() && dt > 0) {
          entry["angular_speed"] = mean_angular_speed(before, final_positions, spec.center, dt);
        }
      }
    } else if (spec.kind == FormationKind::Leader) {
      std::vector<Eigen::Vector2d> flat;
      std::optional<std::size_t> leader;
      std::vector<std::string> followers;
      for (const auto& id : spec.robots) {
        const std::vector<Eigen::Vector3d> p = positions(trajectories, {id}, -1);
        if (p.empty()) continue;
        if (id == spec.leader) {
          leader = flat.size();
        } else {
          followers.push_back(id);
        }
        flat.push_back(p[0].head<2>());
      }
      const LeaderMetrics m = leader_metrics(flat, leader, spec.d0);
      entry = {{"formation", "leader"},
               {"robots", m.robots},
               {"d0", spec.d0},
               {"leader", spec.leader.empty() ? nlohmann::json(nullptr) : nlohmann::json(spec.leader)},
               {"link_factor", kLatticeLinkFactor},
               {"mean_link_error", m.mean_link_error},
               {"max_link_error", m.max_link_error},
               {"detached_fraction", m.detached_fraction}};
      // How far the leader and the followers' centroid moved from the first logged tick to the last: a
      // formation that keeps its links but stays behind has a small followers_travel.
      const auto centroid = [](const std::vector<Eigen::Vector3d>& points) {
        Eigen::Vector2d c(0, 0);
        for (const auto& p : points) c += p.head<2>();
        return Eigen::Vector2d(c / static_cast<double>(points.size()));
      };
      if (leader) {
        const auto first = positions(trajectories, {spec.leader}, 0);
        if (!first.empty()) entry["leader_travel"] = (flat[*leader] - first[0].head<2>()).norm();
      }
      const auto followers_first = positions(trajectories, followers, 0);
      const auto followers_last = positions(trajectories, followers, -1);
      if (!followers_first.empty() && followers_first.size() == followers_last.size()) {
        entry["followers_travel"] = (centroid(followers_last) - centroid(followers_first)).norm();
      }
    } else {
      std::vector<Eigen::Vector2d> flat;
      for (const auto& p : final_positions) flat.push_back(p.head<2>());
      const LatticeMetrics m = lattice_metrics(flat, spec.d0);
      entry = {{"formation", "lattice"},
               {"robots", m.robots},
               {"d0", spec.d0},
               {"link_factor", kLatticeLinkFactor},
               {"links", m.links},
               {"mean_link_error", m.mean_link_error},
               {"max_link_error", m.max_link_error},
               {"well_linked_fraction", m.well_linked_fraction}};
    }
    entry["controller"] = spec.controller;
    add_convergence(entry, group);
    out[spec.group] = entry;
  }
  return out;
}

nlohmann::json arena_json(const scenario::Scenario& scenario) {
  const auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json boxes = nlohmann::json::array();
  for (const auto& box : scenario.arena.boxes) {
    boxes.push_back({{"id", box.id}, {"position", vec(box.position)}, {"size", vec(box.size)}, {"yaw", box.yaw}});
  }
  nlohmann::json cylinders = nlohmann::json::array();
  for (const auto& cylinder : scenario.arena.cylinders) {
    cylinders.push_back({{"id", cylinder.id}, {"position", vec(cylinder.position)}, {"radius", cylinder.radius},
                         {"height", cylinder.height}});
  }
  return {{"size", vec(scenario.arena.size)},
          {"center", vec(scenario.arena.center)},
          {"boxes", boxes},
          {"cylinders", cylinders}};
}

nlohmann::json contacts_json(const Timeline& timeline) {
  nlohmann::json out = {{"distance", timeline.options.contact_distance},
                        {"release_margin", timeline.options.contact_release}};
  out["collisions"] = timeline.contacts ? timeline.contacts->total_collisions : 0;
  out["max_simultaneous"] = timeline.contacts ? timeline.contacts->max_simultaneous : 0;
  return out;
}

nlohmann::json make_summary(const scenario::Scenario& scenario, const nlohmann::json& world_result,
                            const Trajectories& trajectories, const nlohmann::json& processes) {
  return make_summary(scenario, world_result, trajectories, processes,
                      compute_timeline(formation_specs(scenario), trajectories));
}

nlohmann::json make_summary(const scenario::Scenario& scenario, const nlohmann::json& world_result,
                            const Trajectories& trajectories, const nlohmann::json& processes,
                            const Timeline& timeline) {
  nlohmann::json s;
  s["scenario"] = scenario.file;
  s["seed"] = scenario.experiment.random_seed;
  s["mode"] = world_result.value("mode", scenario::to_string(scenario.cosim.mode));
  s["completed"] = world_result.value("completed", false);
  s["ticks"] = world_result.value("ticks", 0);
  s["simulated_time"] = world_result.value("time", 0.0);
  s["wall_time"] = world_result.value("wall_time", 0.0);
  s["real_time_factor"] = world_result.value("real_time_factor", 0.0);
  s["robots"] = world_result.value("robots", nlohmann::json::array());
  s["formation"] = formation_metrics(trajectories, timeline);
  s["messages"] = {{"missed_commands", world_result.value("missed_commands", 0)},
                   {"range_and_bearing", world_result.value("range_and_bearing", nlohmann::json::object())},
                   {"network", world_result.value("network", nlohmann::json::object())}};
  s["robot_collisions"] = world_result.value("robot_collisions", 0);
  s["foot_bot_contacts"] = contacts_json(timeline);
  s["arena"] = arena_json(scenario);
  s["profile_ms_per_tick"] = world_result.value("profile_ms_per_tick", nlohmann::json::object());
  s["timing"] = {{"round_trip_ms", world_result.value("round_trip_ms", nlohmann::json::object())},
                 {"tick_wall_ms", world_result.value("tick_wall_ms", nlohmann::json::object())},
                 {"reading_spread", world_result.value("reading_spread", 0.0)},
                 {"reading_offset_ms", world_result.value("reading_offset_ms", nlohmann::json::object())},
                 {"startup", world_result.value("startup", nlohmann::json::object())},
                 {"startup_resends", world_result.value("startup_resends", 0)},
                 {"repair_resends", world_result.value("repair_resends", 0)},
                 {"run_end_epoch_s", world_result.value("run_end_epoch_s", 0.0)}};
  s["faults"] = {{"injected", nlohmann::json::array()},
                 {"observed", world_result.value("events", nlohmann::json::array())}};
  s["processes"] = processes;
  return s;
}

void merge_agent_reports(nlohmann::json& summary, const std::string& agents_dir, const std::string& run_token) {
  if (!summary.contains("robots") || !summary["robots"].is_array()) return;
  for (auto& robot : summary["robots"]) {
    nlohmann::json report;
    std::ifstream in(agents_dir + "/" + robot.value("id", std::string()) + ".json");
    if (in) {
      try {
        report = nlohmann::json::parse(in);
      } catch (const std::exception&) {
        report = nullptr;
      }
    }
    const bool ours = report.is_object() && report.value("run_token", nlohmann::json()) == run_token;
    robot["readings_ignored"] = ours ? report.value("readings_ignored", nlohmann::json()) : nlohmann::json();
    robot["readings_ignored_by"] = ours ? report.value("readings_ignored_by", nlohmann::json()) : nlohmann::json();
  }
}

}  // namespace swarm::orchestrator
