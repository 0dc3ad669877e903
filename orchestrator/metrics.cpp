#include "orchestrator/metrics.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace swarm::orchestrator {

LineMetrics line_metrics(const std::vector<Eigen::Vector2d>& points, double d0) {
  if (points.size() < 2) throw std::invalid_argument("line metrics need at least two robots");
  LineMetrics m;
  m.robots = points.size();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  // The best-fit line runs along the scatter's principal axis; the residual is along the other axis.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  const Eigen::Vector2d normal = solver.eigenvectors().col(0);     // smallest eigenvalue
  const Eigen::Vector2d direction = solver.eigenvectors().col(1);  // largest
  double sum_sq = 0;
  std::vector<double> along;
  for (const auto& p : points) {
    const double off = (p - mean).dot(normal);
    sum_sq += off * off;
    along.push_back((p - mean).dot(direction));
  }
  m.rms_distance = std::sqrt(sum_sq / static_cast<double>(points.size()));
  std::sort(along.begin(), along.end());
  double total = 0;
  for (std::size_t i = 1; i < along.size(); ++i) {
    const double spacing = along[i] - along[i - 1];
    total += spacing;
    m.max_spacing_error = std::max(m.max_spacing_error, std::abs(spacing - d0) / d0);
  }
  m.mean_spacing = total / static_cast<double>(along.size() - 1);
  return m;
}

CircleMetrics circle_metrics(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector2d& center,
                             double target_altitude) {
  if (points.size() < 2) throw std::invalid_argument("circle metrics need at least two robots");
  CircleMetrics m;
  m.robots = points.size();
  std::vector<double> angles;
  double min_r = INFINITY, max_r = 0, sum_r = 0, sum_z = 0;
  for (const auto& p : points) {
    const Eigen::Vector2d rel = p.head<2>() - center;
    const double r = rel.norm();
    min_r = std::min(min_r, r);
    max_r = std::max(max_r, r);
    sum_r += r;
    sum_z += p.z();
    m.max_altitude_error = std::max(m.max_altitude_error, std::abs(p.z() - target_altitude));
    angles.push_back(std::atan2(rel.y(), rel.x()));
  }
  const double n = static_cast<double>(points.size());
  m.mean_radius = sum_r / n;
  m.radius_spread = m.mean_radius > 0 ? (max_r - min_r) / m.mean_radius : 0;
  m.mean_altitude = sum_z / n;
  std::sort(angles.begin(), angles.end());
  const double ideal = 2 * M_PI / n;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double next = i + 1 < angles.size() ? angles[i + 1] : angles[0] + 2 * M_PI;
    m.max_gap_error = std::max(m.max_gap_error, std::abs((next - angles[i]) - ideal));
  }
  return m;
}

double mean_angular_speed(const std::vector<Eigen::Vector3d>& before, const std::vector<Eigen::Vector3d>& after,
                          const Eigen::Vector2d& center, double dt) {
  if (before.size() != after.size() || before.empty() || dt <= 0) {
    throw std::invalid_argument("angular speed needs two snapshots of the same robots and dt > 0");
  }
  double sum = 0;
  for (std::size_t i = 0; i < before.size(); ++i) {
    const double a0 = std::atan2(before[i].y() - center.y(), before[i].x() - center.x());
    const double a1 = std::atan2(after[i].y() - center.y(), after[i].x() - center.x());
    sum += std::remainder(a1 - a0, 2 * M_PI) / dt;
  }
  return sum / static_cast<double>(before.size());
}

std::vector<std::pair<std::size_t, std::size_t>> close_pairs(const std::vector<Eigen::Vector2d>& points,
                                                              double distance) {
  if (!(distance > 0)) throw std::invalid_argument("close_pairs needs a positive distance");
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  // Cells `distance` wide: a close pair lies in the same or an adjacent cell.
  const auto cell_of = [distance](const Eigen::Vector2d& p) {
    return std::pair<long long, long long>(static_cast<long long>(std::floor(p.x() / distance)),
                                           static_cast<long long>(std::floor(p.y() / distance)));
  };
  const auto key = [](long long cx, long long cy) {
    return static_cast<unsigned long long>(cx) * 0x9E3779B97F4A7C15ULL ^ static_cast<unsigned long long>(cy);
  };
  std::unordered_map<unsigned long long, std::vector<std::size_t>> grid;
  std::vector<std::pair<long long, long long>> cells;
  cells.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    cells.push_back(cell_of(points[i]));
    grid[key(cells[i].first, cells[i].second)].push_back(i);
  }
  const double limit = distance * distance;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (long long dx = -1; dx <= 1; ++dx) {
      for (long long dy = -1; dy <= 1; ++dy) {
        const auto found = grid.find(key(cells[i].first + dx, cells[i].second + dy));
        if (found == grid.end()) continue;
        for (std::size_t j : found->second) {
          // Hash collisions can put far cells in one bucket; the distance test below rejects them.
          if (j <= i) continue;
          if ((points[j] - points[i]).squaredNorm() < limit) pairs.emplace_back(i, j);
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

LatticeMetrics lattice_metrics(const std::vector<Eigen::Vector2d>& points, double d0, double link_factor) {
  if (points.size() < 2) throw std::invalid_argument("lattice metrics need at least two robots");
  if (!(d0 > 0) || !(link_factor > 0)) throw std::invalid_argument("lattice metrics need d0 > 0 and a link factor > 0");
  LatticeMetrics m;
  m.robots = points.size();
  const auto links = close_pairs(points, link_factor * d0);
  m.links = links.size();
  if (links.empty()) {
    m.mean_link_error = 1;
    m.max_link_error = 1;
    return m;
  }
  std::vector<std::size_t> degree(points.size(), 0);
  double sum = 0;
  for (const auto& [i, j] : links) {
    const double error = std::abs((points[j] - points[i]).norm() - d0) / d0;
    sum += error;
    m.max_link_error = std::max(m.max_link_error, error);
    ++degree[i];
    ++degree[j];
  }
  m.mean_link_error = sum / static_cast<double>(links.size());
  const auto well = std::count_if(degree.begin(), degree.end(), [](std::size_t d) { return d >= 2; });
  m.well_linked_fraction = static_cast<double>(well) / static_cast<double>(points.size());
  return m;
}

LeaderMetrics leader_metrics(const std::vector<Eigen::Vector2d>& points, std::optional<std::size_t> leader,
                             double d0, double link_factor) {
  if (points.size() < 2) throw std::invalid_argument("leader metrics need at least two robots");
  if (!(d0 > 0) || !(link_factor > 0)) throw std::invalid_argument("leader metrics need d0 > 0 and a link factor > 0");
  if (leader && *leader >= points.size()) throw std::invalid_argument("leader index out of range");
  LeaderMetrics m;
  m.robots = points.size();
  const std::size_t n = points.size();
  double sum = 0;
  std::size_t links = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (leader && i == *leader) continue;
    // The nearest two others. In a formed group many distances tie near d0; which of them is picked does not
    // change the error much, so ties simply go to the lower index.
    std::vector<std::size_t> others;
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i) others.push_back(j);
    }
    const std::size_t take = std::min<std::size_t>(2, others.size());
    std::partial_sort(others.begin(), others.begin() + static_cast<long>(take), others.end(),
                      [&](std::size_t a, std::size_t b) {
                        const double da = (points[a] - points[i]).squaredNorm();
                        const double db = (points[b] - points[i]).squaredNorm();
                        return da < db || (da == db && a < b);
                      });
    for (std::size_t k = 0; k < take; ++k) {
      const double error = std::abs((points[others[k]] - points[i]).norm() - d0) / d0;
      sum += error;
      m.max_link_error = std::max(m.max_link_error, error);
      ++links;
    }
  }
  if (links > 0) m.mean_link_error = sum / static_cast<double>(links);
  if (!leader) {
    m.detached_fraction = 1;
    return m;
  }
  // The leader's cluster: breadth-first from it over pairs closer than link_factor d0.
  std::vector<std::vector<std::size_t>> close(n);
  for (const auto& [i, j] : close_pairs(points, link_factor * d0)) {
    close[i].push_back(j);
    close[j].push_back(i);
  }
  std::vector<bool> reached(n, false);
  std::vector<std::size_t> queue = {*leader};
  reached[*leader] = true;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    for (std::size_t j : close[queue[head]]) {
      if (!reached[j]) {
        reached[j] = true;
        queue.push_back(j);
      }
    }
  }
  const std::size_t followers = n - 1;
  const std::size_t attached = queue.size() - 1;
  m.detached_fraction = followers == 0 ? 0.0 : static_cast<double>(followers - attached) / static_cast<double>(followers);
  return m;
}

}  // namespace swarm::orchestrator
