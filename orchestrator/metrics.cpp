#include "orchestrator/metrics.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

}  // namespace swarm::orchestrator
