#include "localizer/radio_estimators.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "localizer/radio_solve.h"
#include "shared/util/error.h"

namespace bimodal {

namespace {

struct MethodName {
  RadioMethod method;
  std::string_view name;
};
constexpr MethodName kMethodNames[] = {
    {RadioMethod::kMaximumLikelihood, "ml"},  {RadioMethod::kLeastSquares, "wnls"},
    {RadioMethod::kCircles, "circles"},       {RadioMethod::kStrongestCell, "strongest"},
    {RadioMethod::kCentroid, "centroid"},     {RadioMethod::kFingerprint, "fingerprint"},
    {RadioMethod::kNearestNeighbours, "knn"},
};

// The standard normal quantile, by bisection on erfc (baselines only).
double NormalQuantile(double probability) {
  double low = -10.0;
  double high = 10.0;
  for (int i = 0; i < 100; ++i) {
    const double middle = 0.5 * (low + high);
    (0.5 * std::erfc(-middle / std::sqrt(2.0)) < probability ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

// The range from the mast of `link` within which the phone is with
// `coverage`: the one-sided quantile of the shadowing.
double RangeBound(const RadioContext& context, const RadioLink& link, double coverage,
                  double max_range_m) {
  return RangeAtSigmas(context, link, NormalQuantile(coverage), max_range_m);
}

// A baseline's answer does not change with the geometry, but it is no point
// fix when the report cannot give one: it says so like the others.
void MarkCoarse(const RadioObservation& observation, const RadioEstimatorOptions& options,
                RadioFix& fix) {
  fix.reason = WhyCoarse(observation, options);
  if (!fix.reason.empty()) fix.status = RadioStatus::kCoarse;
}

class StrongestCellEstimator final : public RadioEstimator {
 public:
  explicit StrongestCellEstimator(const RadioEstimatorOptions& options) : options_(options) {}
  RadioMethod method() const override { return RadioMethod::kStrongestCell; }

 protected:
  RadioFix EstimateFromCells(const RadioObservation& observation,
                             const RadioContext& context) const override {
    const RadioLink& strongest = observation.links.front();
    RadioFix fix = IsotropicFix(
        strongest.cell->position_in_enu,
        RangeBound(context, strongest, options_.coverage, options_.max_range_m), options_.coverage);
    fix.cells_used = 1;
    MarkCoarse(observation, options_, fix);
    return fix;
  }

 private:
  RadioEstimatorOptions options_;
};

// Weights by received power in milliwatts, so that the centroid leans to the
// strong (near) cells; the radius is the smallest circle about the centroid
// that contains one heard cell's range bound (each holds the phone with the
// coverage, so this one does too).
class CentroidEstimator final : public RadioEstimator {
 public:
  explicit CentroidEstimator(const RadioEstimatorOptions& options) : options_(options) {}
  RadioMethod method() const override { return RadioMethod::kCentroid; }

 protected:
  RadioFix EstimateFromCells(const RadioObservation& observation,
                             const RadioContext& context) const override {
    const double strongest_dbm = observation.links.front().rss_dbm;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double total = 0.0;
    for (const RadioLink& link : observation.links) {
      // Relative to the strongest, so that the weights neither under- nor overflow.
      const double weight = std::pow(10.0, (link.rss_dbm - strongest_dbm) / 10.0);
      sum += weight * link.cell->position_in_enu;
      total += weight;
    }
    const Eigen::Vector2d centroid = sum / total;
    double radius_m = std::numeric_limits<double>::infinity();
    for (const RadioLink& link : observation.links) {
      radius_m = std::min(radius_m,
                          (link.cell->position_in_enu - centroid).norm() +
                              RangeBound(context, link, options_.coverage, options_.max_range_m));
    }
    RadioFix fix = IsotropicFix(centroid, radius_m, options_.coverage);
    fix.cells_used = static_cast<int>(observation.links.size());
    MarkCoarse(observation, options_, fix);
    return fix;
  }

 private:
  RadioEstimatorOptions options_;
};

class MaximumLikelihoodEstimator final : public ModelBasedEstimator {
 public:
  using ModelBasedEstimator::ModelBasedEstimator;
  RadioMethod method() const override { return RadioMethod::kMaximumLikelihood; }

 protected:
  RadioFix EstimatePoint(const RadioObservation& observation,
                         const RadioContext& context) const override {
    const RssLikelihood likelihood(observation, context);
    const EnuBox box =
        SearchBox(observation, context, options().search_sigmas, options().max_range_m);
    const GridPosterior posterior = ComputeGridPosterior(likelihood, box, options());
    // Refine the heaviest node; keep the refinement if it went uphill in
    // likelihood and stayed local (within two grid steps: where a model
    // hardly falls with distance, the likelihood of a weak cell can keep
    // rising out of the search area, which is the prior).
    Eigen::Vector2d estimate = posterior.mode;
    const LeastSquaresResult refined = SolveLeastSquares2d(
        [&](const Eigen::Vector2d& x) { return likelihood.WhitenedResiduals(x); },
        likelihood.size(), posterior.mode);
    if (refined.position.allFinite() &&
        (refined.position - posterior.mode).lpNorm<Eigen::Infinity>() <= 2.0 * posterior.step_m &&
        likelihood.LogLikelihood(refined.position) >= likelihood.LogLikelihood(estimate)) {
      estimate = refined.position;
    }
    // A maximum on the edge of the search area is the prior's, not the data's.
    const Eigen::Vector2d margin = Eigen::Vector2d::Constant(2.0 * posterior.step_m);
    if (!InBox(EnuBox{box.min + margin, box.max - margin}, estimate)) {
      // The posterior over the search area is already at hand: no second grid.
      return CoarseFixFromPosterior(
          posterior, observation, options(),
          "the likelihood keeps rising towards the edge of the search area");
    }
    RadioFix fix = FixFromPosterior(posterior, estimate, options().coverage);
    fix.status = RadioStatus::kOk;
    fix.cells_used = likelihood.size();
    return fix;
  }
};

}  // namespace

std::string_view RadioStatusName(RadioStatus status) {
  switch (status) {
    case RadioStatus::kOk:
      return "ok";
    case RadioStatus::kCoarse:
      return "coarse";
    case RadioStatus::kFailed:
      return "failed";
  }
  return "failed";
}

std::string_view RadioMethodName(RadioMethod method) {
  for (const MethodName& entry : kMethodNames) {
    if (entry.method == method) return entry.name;
  }
  return "unknown";
}

std::optional<RadioMethod> ParseRadioMethod(std::string_view name) {
  for (const MethodName& entry : kMethodNames) {
    if (entry.name == name) return entry.method;
  }
  return std::nullopt;
}

RadioFix RadioEstimator::Estimate(const RadioObservation& observation,
                                  const RadioContext& context) const {
  RadioFix fix;
  if (observation.links.empty()) {
    fix.status = RadioStatus::kFailed;
    fix.reason = observation.cells_heard == 0
                     ? "the report hears no cell"
                     : "none of the " + std::to_string(observation.cells_heard) +
                           " cells heard is in the cells table";
  } else {
    fix = EstimateFromCells(observation, context);
  }
  // The last line of defence: no NaN leaves an estimator (a model whose
  // parameters overflow, say), only a failure that says so.
  if (fix.status != RadioStatus::kFailed &&
      !(fix.position_in_enu.allFinite() && fix.covariance.allFinite() &&
        std::isfinite(fix.radius_m))) {
    RadioFix failed;
    failed.status = RadioStatus::kFailed;
    failed.reason = "the model gave non-finite values for this report";
    failed.cells_used = fix.cells_used;
    fix = failed;
  }
  fix.method = method();
  return fix;
}

RadioFix IsotropicFix(const Eigen::Vector2d& position, double radius_m, double coverage) {
  RadioFix fix;
  fix.status = RadioStatus::kOk;
  fix.position_in_enu = position;
  fix.radius_m = radius_m;
  const double variance = radius_m * radius_m / (-2.0 * std::log1p(-coverage));
  fix.covariance = Eigen::Matrix2d::Identity() * variance;
  return fix;
}

double CircularRadius(const Eigen::Matrix2d& covariance, double probability) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(covariance);
  const double largest = std::max(eigen.eigenvalues()(1), 0.0);
  if (!(largest > 0.0) || !std::isfinite(largest)) return std::sqrt(largest);
  const double smallest = std::max(eigen.eigenvalues()(0), 0.0);
  // In the eigenbasis e = (sqrt(l1) z1, sqrt(l2) z2), z standard normal:
  // P(|e| <= r) = integral over |z1| <= r / sqrt(l1) of phi(z1) P(|z2| <=
  // sqrt(r^2 - l1 z1^2) / sqrt(l2)) dz1. With z1 = r sin(t) / sqrt(l1) the
  // integrand is smooth in t (the inner bound becomes r cos(t) / sqrt(l2)),
  // so a midpoint rule in t converges fast, also as l2 -> 0 (a line: the
  // inner probability is 1, and the radius tends to 1.96 sigma at 95%).
  constexpr int kSteps = 200;
  const double sqrt_largest = std::sqrt(largest);
  const double sqrt_smallest = std::sqrt(smallest);
  const auto mass = [&](double radius) {
    double sum = 0.0;
    for (int i = 0; i < kSteps; ++i) {
      const double t = M_PI * ((i + 0.5) / kSteps - 0.5);
      const double z1 = radius * std::sin(t) / sqrt_largest;
      const double inner_bound = radius * std::cos(t);
      const double inner =
          sqrt_smallest == 0.0 ? 1.0 : std::erf(inner_bound / (sqrt_smallest * std::sqrt(2.0)));
      sum += std::exp(-0.5 * z1 * z1) * inner * std::cos(t);
    }
    return sum * (M_PI / kSteps) * radius / sqrt_largest / std::sqrt(2.0 * M_PI);
  };
  // Between the line's radius (1D quantile, below) and the isotropic radius
  // of the larger eigenvalue (above).
  double low = 0.0;
  double high = sqrt_largest * std::sqrt(-2.0 * std::log1p(-probability));
  for (int i = 0; i < 60; ++i) {
    const double middle = 0.5 * (low + high);
    (mass(middle) < probability ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

void RadioEstimatorOptions::Check() const {
  CheckOption(coverage > 0.0 && coverage < 1.0, "radio coverage (--coverage) must be in (0, 1)");
  CheckOption(max_circles >= 0, "radio max_circles (--circles) must be >= 0");
  CheckOption(std::isfinite(search_sigmas) && search_sigmas > 0.0,
              "radio search_sigmas must be > 0");
  CheckOption(std::isfinite(max_range_m) && max_range_m >= 100.0,
              "radio max_range_m (--max-range) must be >= 100 m");
  CheckOption(grid_nodes >= 3 && grid_nodes <= 1001, "radio grid_nodes must be in [3, 1001]");
  CheckOption(max_grid_passes >= 1, "radio max_grid_passes must be >= 1");
  CheckOption(start_grid_nodes >= 2 && start_grid_nodes <= 1001,
              "radio start_grid_nodes must be in [2, 1001]");
  CheckOption(std::isfinite(min_cell_spread_m) && min_cell_spread_m >= 0.0,
              "radio min_cell_spread_m must be >= 0");
  CheckOption(occupancy_flat_share > 0.0 && occupancy_flat_share <= 1.0,
              "radio occupancy_flat_share (--occupancy-flat-share) must be in (0, 1]");
}

std::unique_ptr<RadioEstimator> MakeRadioEstimator(RadioMethod method,
                                                   const RadioEstimatorOptions& options) {
  options.Check();
  switch (method) {
    case RadioMethod::kMaximumLikelihood:
      return std::make_unique<MaximumLikelihoodEstimator>(options);
    case RadioMethod::kLeastSquares:
      return MakeLeastSquaresEstimator(options);
    case RadioMethod::kCircles:
      return MakeCirclesEstimator(options);
    case RadioMethod::kStrongestCell:
      return std::make_unique<StrongestCellEstimator>(options);
    case RadioMethod::kCentroid:
      return std::make_unique<CentroidEstimator>(options);
    case RadioMethod::kFingerprint:
    case RadioMethod::kNearestNeighbours:
      throw ConfigError(std::string("radio method '") + std::string(RadioMethodName(method)) +
                        "' needs a fingerprint (--fingerprint)");
  }
  throw ConfigError("unknown radio method");
}

}  // namespace bimodal
