#include "orchestrator/summary.hpp"

#include <cmath>

#include "orchestrator/metrics.hpp"
#include "robot_agent/control_interface/controller.hpp"

namespace swarm::orchestrator {
namespace {

// The robots driven by controller definition `controller_id`, in scenario order.
std::vector<std::string> robots_with(const scenario::Scenario& scenario, const std::string& controller_id) {
  std::vector<std::string> ids;
  for (const auto& r : scenario.robots) {
    if (r.controller == controller_id) ids.push_back(r.id);
  }
  return ids;
}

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

}  // namespace

nlohmann::json formation_metrics(const scenario::Scenario& scenario, const Trajectories& trajectories) {
  nlohmann::json out = nlohmann::json::object();
  if (trajectories.ticks.empty()) return out;
  for (const auto& def : scenario.controllers) {
    const agent::ControllerInfo* info = agent::find_controller(def.name);
    if (info == nullptr) continue;
    const std::vector<std::string> ids = robots_with(scenario, def.id);
    const std::map<std::string, double> params = agent::resolve_params(*info, def.params);
    const std::vector<Eigen::Vector3d> final_positions = positions(trajectories, ids, -1);
    if (final_positions.size() < 2) continue;
    if (def.name == "spring_damper_line") {
      std::vector<Eigen::Vector2d> flat;
      for (const auto& p : final_positions) flat.push_back(p.head<2>());
      const double d0 = params.at("d0");
      const LineMetrics m = line_metrics(flat, d0);
      out[def.id] = {{"formation", "line"},
                     {"robots", m.robots},
                     {"d0", d0},
                     {"rms_distance_to_line", m.rms_distance},
                     {"mean_spacing", m.mean_spacing},
                     {"max_spacing_error", m.max_spacing_error}};
    } else if (def.name == "eye_bot_circle") {
      const Eigen::Vector2d center(params.count("centre_x") ? params.at("centre_x") : 0.0,
                                   params.count("centre_y") ? params.at("centre_y") : 0.0);
      const double altitude = params.at("altitude");
      const CircleMetrics m = circle_metrics(final_positions, center, altitude);
      nlohmann::json entry = {{"formation", "circle"},
                              {"robots", m.robots},
                              {"target_radius", params.at("radius")},
                              {"mean_radius", m.mean_radius},
                              {"radius_spread", m.radius_spread},
                              {"max_angular_gap_error_deg", m.max_gap_error * 180.0 / M_PI},
                              {"target_altitude", altitude},
                              {"mean_altitude", m.mean_altitude},
                              {"max_altitude_error", m.max_altitude_error}};
      // Orbit speed over the last simulated second (or what the log has).
      const std::size_t rows = trajectories.ticks.size();
      std::size_t back = 1;
      while (back + 1 < rows && trajectories.times[rows - 1] - trajectories.times[rows - 1 - back] < 1.0) ++back;
      if (rows > back) {
        const auto before = positions(trajectories, ids, -1 - static_cast<long>(back));
        const double dt = trajectories.times[rows - 1] - trajectories.times[rows - 1 - back];
        if (before.size() == final_positions.size() && dt > 0) {
          entry["angular_speed"] = mean_angular_speed(before, final_positions, center, dt);
        }
      }
      out[def.id] = entry;
    }
  }
  return out;
}

nlohmann::json make_summary(const scenario::Scenario& scenario, const nlohmann::json& world_result,
                            const Trajectories& trajectories, const nlohmann::json& processes) {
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
  s["formation"] = formation_metrics(scenario, trajectories);
  s["messages"] = {{"missed_commands", world_result.value("missed_commands", 0)},
                   {"range_and_bearing", world_result.value("range_and_bearing", nlohmann::json::object())}};
  s["robot_collisions"] = world_result.value("robot_collisions", 0);
  s["profile_ms_per_tick"] = world_result.value("profile_ms_per_tick", nlohmann::json::object());
  s["faults"] = {{"injected", nlohmann::json::array()},
                 {"observed", world_result.value("events", nlohmann::json::array())}};
  s["processes"] = processes;
  return s;
}

}  // namespace swarm::orchestrator
