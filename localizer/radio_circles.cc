// The paper's method (3.2, eq. 6). Each pair of cells (i, j) gives
// log10 k = log10 d_i - log10 d_j from the median ranges of their powers (for
// the log-distance model exactly (A_i - A_j) / (10 n), A = P0 - rss), with
// the variance of eq. 6; its Apollonius circle is the zero set of
//   f(x) = log10(|x - c_i|_3D / |x - c_j|_3D) - log10 k,
// so f / sd(f) is the circle's distance from x to first order, in units of
// its own uncertainty: the weighted least-squares point of all circles
// minimises their sum of squares.
//
// The paper weights each circle by its own variance and ignores that circles
// sharing a cell are correlated (with all m (m - 1) / 2 pairs, m - 1
// independent differences are counted m / 2 times each). The point is the
// paper's; its covariance is the sandwich (J^T W J)^-1 J^T W C W J
// (J^T W J)^-1 with C the true covariance of the pair residuals, so the
// radius accounts for the correlation to first order. It under-covers all
// the same where the ratios are far from linear (measured in simulation,
// sigma 6 dB, rho 0.5: 85% of the truths within the nominal 95% radius,
// against 95% for wnls; tests/localizer/radio_estimators_test.cc).
//
// Ratios alone have two weaknesses the other estimators do not: far from all
// cells every ratio tends to 1, so the cost flattens out there; and when the
// masts stand on one circle, inversion in that circle keeps every distance
// ratio, so a mirrored point fits as well (broken only weakly by the antenna
// heights). A solution outside the search area is returned as coarse.
#include "localizer/radio_circles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "localizer/radio_solve.h"

namespace bimodal {
namespace {

struct CirclePair {
  int i = 0;
  int j = 0;
};

// All pairs, strongest first: by the weaker cell of the pair, then the
// stronger (links are sorted strongest first, so by index).
std::vector<CirclePair> ChoosePairs(int m, int max_circles) {
  std::vector<CirclePair> pairs;
  for (int j = 1; j < m; ++j) {
    for (int i = 0; i < j; ++i) pairs.push_back({i, j});
  }
  if (max_circles > 0 && static_cast<int>(pairs.size()) > max_circles) pairs.resize(max_circles);
  return pairs;
}

// Ratios fix no scale: test the one the point implies. At x the log ranges
// log10 |x - c_i| exceed the measured ones by s_i; their mean has variance
// 1^T C 1 / m^2 (C the log ranges' covariance: the common shadowing and
// each cell's own). A mean more than 3.5 of its sigmas from 0 means the point
// is at the wrong scale (a mirrored or far solution): the fix is coarse.
std::string ScaleCheck(const RadioObservation& observation, const RadioContext& context,
                       const Eigen::VectorXd& log_range, const Eigen::MatrixXd& covariance,
                       const Eigen::Vector2d& x) {
  const Eigen::Index m = log_range.size();
  double mean = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    mean += std::log10(LinkDistanceM(context, *observation.links[i].cell, x)) - log_range(i);
  }
  mean /= static_cast<double>(m);
  const double sigma = std::sqrt(covariance.sum()) / static_cast<double>(m);
  constexpr double kSigmas = 3.5;
  if (std::abs(mean) <= kSigmas * sigma) return "";
  char text[160];
  std::snprintf(text, sizeof(text),
                "the circles' point puts the phone %.2f times %s than its powers say (more "
                "than %.1f sigma): ratios fix no scale",
                std::pow(10.0, std::abs(mean)), mean > 0 ? "farther" : "nearer", kSigmas);
  return text;
}

class CirclesEstimator final : public ModelBasedEstimator {
 public:
  using ModelBasedEstimator::ModelBasedEstimator;
  RadioMethod method() const override { return RadioMethod::kCircles; }

 protected:
  RadioFix EstimatePoint(const RadioObservation& observation,
                         const RadioContext& context) const override {
    const RssLikelihood likelihood(observation, context);
    const int m = likelihood.size();
    const std::vector<CirclePair> pairs = ChoosePairs(m, options().max_circles);
    const int count = static_cast<int>(pairs.size());
    if (count < 2) {
      return CoarseFix(observation, context, options(),
                       "one circle (--circles 1) is a whole circle, not a point");
    }
    Eigen::VectorXd log_range(m);
    Eigen::VectorXd per_db(m);  // d log10(range) / d rss
    for (int i = 0; i < m; ++i) {
      const RadioLink& link = observation.links[i];
      const double range_m = MedianRangeM(context, *link.cell, link.rss_dbm);
      log_range(i) = std::log10(range_m);
      per_db(i) = -1.0 / (10.0 * LocalExponent(context, *link.cell, range_m));
    }
    const Eigen::MatrixXd log_range_covariance =
        per_db.asDiagonal() * likelihood.covariance() * per_db.asDiagonal();
    Eigen::MatrixXd difference = Eigen::MatrixXd::Zero(count, m);  // B: f noise = B e
    Eigen::VectorXd log_ratio(count);
    Eigen::VectorXd weight_sqrt(count);
    for (int p = 0; p < count; ++p) {
      const auto [i, j] = pairs[p];
      difference(p, i) = 1.0;
      difference(p, j) = -1.0;
      log_ratio(p) = log_range(i) - log_range(j);
      // Eq. 6 with each cell's own sigma and local exponent.
      const double variance = LogRatioVariance(
          std::sqrt(likelihood.covariance()(i, i)), std::sqrt(likelihood.covariance()(j, j)),
          -1.0 / (10.0 * per_db(i)), -1.0 / (10.0 * per_db(j)), context.shadowing_correlation);
      weight_sqrt(p) = 1.0 / std::sqrt(variance);
    }
    LeastSquaresProblem problem;
    problem.what = "circles";
    problem.num_residuals = count;
    problem.residuals = [&](const Eigen::Vector2d& x) {
      Eigen::VectorXd r(count);
      for (int p = 0; p < count; ++p) {
        const auto [i, j] = pairs[p];
        r(p) = weight_sqrt(p) * (std::log10(LinkDistanceM(context, *observation.links[i].cell, x) /
                                            LinkDistanceM(context, *observation.links[j].cell, x)) -
                                 log_ratio(p));
      }
      return r;
    };
    // f's noise is B e, e the log-range errors with covariance C = L L^T
    // (the same at every x).
    problem.whitened_noise =
        [noise = Eigen::MatrixXd(weight_sqrt.asDiagonal() * difference *
                                 Eigen::MatrixXd(log_range_covariance.llt().matrixL()))](
            const Eigen::Vector2d&) { return noise; };
    problem.check = [&](const Eigen::Vector2d& x) {
      return ScaleCheck(observation, context, log_range, log_range_covariance, x);
    };
    RadioFix fix = SolveAndMakeFix(problem, observation, context, options());
    if (fix.status == RadioStatus::kOk) fix.circles = count;
    return fix;
  }
};

}  // namespace

ApolloniusCircle MakeApolloniusCircle(const Eigen::Vector2d& mast_i, double height_i_m,
                                      const Eigen::Vector2d& mast_j, double height_j_m, double k) {
  ApolloniusCircle circle;
  const double k2 = k * k;
  if (std::abs(k2 - 1.0) < 1e-12) {
    // |x - c_i|^2 + h_i^2 = |x - c_j|^2 + h_j^2: the line normal to c_j - c_i
    // through the midpoint moved by (h_j^2 - h_i^2) / (2 D) towards c_j.
    circle.is_line = true;
    const Eigen::Vector2d along = mast_j - mast_i;
    const double distance_m = along.norm();
    circle.center = 0.5 * (mast_i + mast_j);
    if (distance_m > 0.0) {
      circle.center += (height_j_m * height_j_m - height_i_m * height_i_m) /
                       (2.0 * distance_m * distance_m) * along;
    }
    return circle;
  }
  circle.center = (k2 * mast_j - mast_i) / (k2 - 1.0);
  const double distance_m = (mast_i - mast_j).norm();
  const double radius_squared =
      std::pow(k * distance_m / (k2 - 1.0), 2) +
      (height_i_m * height_i_m - k2 * height_j_m * height_j_m) / (k2 - 1.0);
  circle.empty = radius_squared < 0.0;
  circle.radius_m = std::sqrt(std::max(radius_squared, 0.0));
  return circle;
}

double LogRatioVariance(double sigma_i_db, double sigma_j_db, double n_i, double n_j, double rho) {
  const double a = sigma_i_db / (10.0 * n_i);
  const double b = sigma_j_db / (10.0 * n_j);
  return a * a + b * b - 2.0 * rho * a * b;
}

std::unique_ptr<RadioEstimator> MakeCirclesEstimator(const RadioEstimatorOptions& options) {
  return std::make_unique<CirclesEstimator>(options);
}

}  // namespace bimodal
