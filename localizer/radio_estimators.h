// Radio positioning from one measurement report, by any of five estimators
// behind one interface (issue 8):
//   ml        maximum likelihood over position: the Gaussian model of
//             radio_problem.h evaluated on a grid that zooms onto the
//             posterior, then refined; the reference for the others;
//   wnls      weighted non-linear least squares on the ranges each power
//             gives, with their correlation, from the best node of a grid;
//   circles   the paper's method (3.2, eq. 6): an Apollonius circle per pair
//             of cells, and the weighted least-squares point of all circles;
//   strongest the mast of the strongest cell (baseline);
//   centroid  the RSS-weighted centroid of the heard masts, as public
//             cell-location services compute it (baseline);
// and, with a fingerprint learned from drive tests (issue 9,
// fingerprint_estimators.h):
//   fingerprint  maximum likelihood on the fingerprint's likelihood;
//   knn          nearest-neighbour fingerprinting (baseline).
// Each returns a position, a 2x2 covariance and a radius meant to hold the
// truth 95% of the time. A report with fewer than three usable cells, or with
// cells on one line or at one spot, cannot fix a point: every estimator then
// says status "coarse" and the reason, the model-based ones with the
// posterior's mean and the radius holding 95% of it, the baselines with their
// usual answer; so do the model-based ones whose fit leaves the search area
// or knows less than it. A report with no known cell fails.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "localizer/radio_problem.h"

namespace bimodal {

enum class RadioStatus {
  kOk,      // a point fix
  kCoarse,  // an area: too few cells or a degenerate geometry (see reason)
  kFailed,  // no position (no known cell)
};
std::string_view RadioStatusName(RadioStatus status);

enum class RadioMethod {
  kMaximumLikelihood,
  kLeastSquares,
  kCircles,
  kStrongestCell,
  kCentroid,
  kFingerprint,
  kNearestNeighbours,
};
std::string_view RadioMethodName(RadioMethod method);  // "ml", "wnls", ...
std::optional<RadioMethod> ParseRadioMethod(std::string_view name);

struct RadioFix {
  RadioMethod method = RadioMethod::kMaximumLikelihood;
  RadioStatus status = RadioStatus::kFailed;
  std::string reason;  // why the fix is coarse or failed; empty when ok
  Eigen::Vector2d position_in_enu = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // ENU, m^2
  double radius_m = 0.0;  // holds the truth with the options' coverage
  int cells_used = 0;
  int circles = 0;     // Apollonius circles (pairs of cells) used by `circles`
  int iterations = 0;  // of the refinement; grid passes for ml
};

// The radius of the circle about the mean holding `probability` of a 2D
// Gaussian with `covariance` (exact, by integration over the angle; 2.4477
// sigma for an isotropic one at 95%).
double CircularRadius(const Eigen::Matrix2d& covariance, double probability);

struct RadioEstimatorOptions {
  // Share of reports whose error the radius should bound.
  double coverage = 0.95;
  // The paper's "number of circles": pairs of cells used by `circles`,
  // strongest pairs first (by their weaker cell); 0 uses all m (m - 1) / 2.
  int max_circles = 0;
  // Search area: each heard cell's range at rss - search_sigmas * sigma, at
  // most max_range_m (GSM's timing-advance limit is 35 km).
  double search_sigmas = 3.5;
  double max_range_m = 35000.0;
  // ml: nodes per side of each grid pass; passes zoom onto the box holding
  // 99.9% of the posterior until it spans at least a quarter of the grid.
  int grid_nodes = 81;
  int max_grid_passes = 5;
  // wnls and circles start from the best node of a grid this size.
  int start_grid_nodes = 41;
  // Cells whose masts spread less than this across their narrowest direction
  // (1-sigma) are a line or a spot: the fix is coarse.
  double min_cell_spread_m = 10.0;
  // fingerprint (and the fusion filter on a fingerprint): the flat share of
  // the occupancy prior (FingerprintModel::LogOccupancy); 1 is a flat prior.
  // Jiading, crossval --track --test-every 8, the fingerprint trained and
  // its temperature calibrated with the share: 0.1 gives the fingerprint
  // method a median of 100.2 m, p95 623 m and coverage 0.958, against
  // 102.9 m, 664 m and 0.927 with a flat prior. But the temperature it is
  // calibrated with flattens the likelihood the tracker weighs: track median
  // 133.4 m against 114.5 m (125.6 m with FusionOptions::track_occupancy;
  // 114.3 and 112.7 m with track_radio_power 1, p95 582 and 566 m against
  // 508 m). So 1 until tracking gains from it.
  double occupancy_flat_share = 1.0;

  // Throws ConfigError naming the field.
  void Check() const;
};

class RadioEstimator {
 public:
  virtual ~RadioEstimator() = default;
  virtual RadioMethod method() const = 0;
  // Never throws for a valid context; a report it cannot place is a fix with
  // status kFailed and the reason.
  RadioFix Estimate(const RadioObservation& observation, const RadioContext& context) const;

 protected:
  // The fix from an observation with at least one known cell.
  virtual RadioFix EstimateFromCells(const RadioObservation& observation,
                                     const RadioContext& context) const = 0;
};

// An isotropic fix whose CircularRadius at `coverage` is `radius_m`.
RadioFix IsotropicFix(const Eigen::Vector2d& position, double radius_m, double coverage);

// Throws ConfigError if `options` fail Check(), and for the fingerprint
// methods (MakeFingerprintEstimator makes them).
std::unique_ptr<RadioEstimator> MakeRadioEstimator(RadioMethod method,
                                                   const RadioEstimatorOptions& options);

}  // namespace bimodal
