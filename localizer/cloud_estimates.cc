// Point estimates of a particle cloud (cloud_estimates.h).
#include "localizer/cloud_estimates.h"

#include <algorithm>
#include <cmath>

namespace bimodal {

Eigen::Vector2d CentralMean(const std::vector<Eigen::Vector2d>& points, int shifts) {
  if (points.empty()) return Eigen::Vector2d::Zero();
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) center += p;
  center /= static_cast<double>(points.size());
  std::vector<std::pair<double, size_t>> by_distance(points.size());
  for (int shift = 0; shift < shifts; ++shift) {
    for (size_t i = 0; i < points.size(); ++i) by_distance[i] = {(points[i] - center).norm(), i};
    const size_t half = (points.size() + 1) / 2;
    std::nth_element(by_distance.begin(), by_distance.begin() + static_cast<long>(half) - 1,
                     by_distance.end());
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (size_t k = 0; k < half; ++k) sum += points[by_distance[k].second];
    center = sum / static_cast<double>(half);
  }
  return center;
}

size_t CountWithin(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& center,
                   double radius) {
  size_t count = 0;
  for (const Eigen::Vector2d& x : points) count += (x - center).norm() <= radius ? 1 : 0;
  return count;
}

std::pair<Eigen::Vector2d, size_t> DensestCentre(const std::vector<Eigen::Vector2d>& points,
                                                 double radius) {
  constexpr int kMaxShifts = 50;
  if (points.empty()) return {Eigen::Vector2d::Zero(), 0};
  const double n = static_cast<double>(points.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& x : points) mean += x / n;
  double spread = 0.0;  // the trace of the covariance
  for (const Eigen::Vector2d& x : points) spread += (x - mean).squaredNorm() / n;
  const double h = std::max(0.5 * radius, std::sqrt(spread / 2.0) * std::pow(n, -1.0 / 6.0));
  const double inverse_two_h2 = 1.0 / (2.0 * h * h);
  const auto weight = [inverse_two_h2](const Eigen::Vector2d& x, const Eigen::Vector2d& center) {
    return std::exp(-(x - center).squaredNorm() * inverse_two_h2);
  };
  const size_t step = std::max<size_t>(1, points.size() / kDensestStarts);
  Eigen::Vector2d center = points[0];
  double best_density = -1.0;
  for (size_t i = 0; i < points.size(); i += step) {
    double density = 0.0;
    for (const Eigen::Vector2d& x : points) density += weight(x, points[i]);
    if (density > best_density) {
      best_density = density;
      center = points[i];
    }
  }
  for (int shift = 0; shift < kMaxShifts; ++shift) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double total = 0.0;
    for (const Eigen::Vector2d& x : points) {
      const double w = weight(x, center);
      sum += w * x;
      total += w;
    }
    const Eigen::Vector2d next = sum / total;
    const bool settled = (next - center).norm() <= 1e-4 * h;
    center = next;
    if (settled) break;
  }
  return {center, CountWithin(points, center, radius)};
}

}  // namespace bimodal
