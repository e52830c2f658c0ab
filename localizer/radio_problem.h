// One measurement report as the radio estimators see it: the heard cells
// found in the cells table, strongest first, and the Gaussian measurement
// model that the configured propagation model gives them.
//
// Measurement model (paper, 3.2): the reported power of cell i at position x
// is rss_i = mean_i(x) + e_i, e ~ N(0, Sigma), Sigma_ij = sigma_i sigma_j
// (rho + (1 - rho) delta_ij): log-normal shadowing of sigma_i dB whose common
// part correlates any two cells by rho (the simulator's own model, and the
// rho of eq. 6). Positions are ENU metres on flat ground (shared/radio/cell.h).
#pragma once

#include <algorithm>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "shared/radio/cell.h"
#include "shared/radio/propagation.h"
#include "shared/tables/reports.h"

namespace bimodal {

// The model and what goes with it: one per localizer run.
struct RadioContext {
  const PropagationModel* model = nullptr;
  double shadowing_correlation = 0.0;  // rho in [0, 1)
  double receiver_height_m = kDefaultReceiverHeightM;
};

struct RadioLink {
  const RadioCell* cell = nullptr;
  double rss_dbm = 0.0;
};

struct RadioObservation {
  std::vector<RadioLink> links;               // heard cells of the table, strongest first
  std::vector<std::string> unknown_cell_ids;  // heard but absent from the table
  int cells_heard = 0;                        // all cells of the report
};

// Cells by id, for matching reports.
class CellIndex {
 public:
  explicit CellIndex(const std::vector<RadioCell>& cells);
  const RadioCell* Find(const std::string& cell_id) const;

 private:
  std::unordered_map<std::string, const RadioCell*> by_id_;
};

// The report's cells found in `index`, strongest first (ties in report
// order). Duplicates were dealt with by the report reader.
RadioObservation Observe(const Report& report, const CellIndex& index);

// The shadowing sigma used for `cell`: the model's, floored at 0.5 dB so that
// Sigma stays invertible (1 dB quantisation alone adds 0.29 dB).
double LinkSigmaDb(const RadioContext& context, const RadioCell& cell);

// The smallest range the estimators use (m): a power at or above the mean
// at the foot of the mast puts the phone there, not at distance 0.
inline constexpr double kMinRangeM = 1.0;

// The 3D antenna-phone distance at which the mean power is `rss_dbm` (the
// median range: shadowing is symmetric in dB), at least the height
// difference and kMinRangeM.
double MedianRangeM(const RadioContext& context, const RadioCell& cell, double rss_dbm);

// The horizontal range from the mast of `link` at which the mean power is
// the measured one weakened by `sigmas` shadowing sigmas: beyond it the
// shadowing would have to be stronger than that. At least 10 m (a phone at
// the mast still gets an area), at most `max_range_m`.
double RangeAtSigmas(const RadioContext& context, const RadioLink& link, double sigmas,
                     double max_range_m);

// The local path-loss exponent -d mean / d (10 log10 d) at 3D distance
// `distance_m` (n itself for the log-distance model beyond its clamp), floored
// at 1 so that a flat stretch of a model (a clamp) does not give infinite
// range uncertainty.
double LocalExponent(const RadioContext& context, const RadioCell& cell, double distance_m);

// 3D distance from the antenna of `cell` to a phone at `position_in_enu`.
double LinkDistanceM(const RadioContext& context, const RadioCell& cell,
                     const Eigen::Vector2d& position_in_enu);

// The Gaussian measurement model of one observation (see the file comment).
class RssLikelihood {
 public:
  RssLikelihood(const RadioObservation& observation, const RadioContext& context);

  int size() const { return static_cast<int>(rss_dbm_.size()); }
  const Eigen::VectorXd& rss_dbm() const { return rss_dbm_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }

  Eigen::VectorXd Means(const Eigen::Vector2d& position_in_enu) const;
  // L^-1 (rss - mean(x)) with Sigma = L L^T: unit-variance, uncorrelated.
  Eigen::VectorXd WhitenedResiduals(const Eigen::Vector2d& position_in_enu) const;
  // log p(rss | x), including the normalising constant.
  double LogLikelihood(const Eigen::Vector2d& position_in_enu) const;
  // d mean / d x (size() x 2) by central differences of 0.5 m.
  Eigen::MatrixXd MeanJacobian(const Eigen::Vector2d& position_in_enu) const;

 private:
  std::vector<RadioLink> links_;
  RadioContext context_;
  Eigen::VectorXd rss_dbm_;
  Eigen::MatrixXd covariance_;
  Eigen::MatrixXd inverse_sqrt_;  // L^-1
  double log_normaliser_ = 0.0;
};

// Cramer-Rao lower bound on the covariance of any unbiased position estimate
// from the cells of `likelihood` at `position_in_enu`: (J^T Sigma^-1 J)^-1, J
// the Jacobian of the mean powers (Patwari et al. 2003; with rho = 0 and the
// log-distance model it is b sum u u^T / d^2 inverted, b = (10 n / (sigma
// ln 10))^2). Infinite (all entries) when the geometry leaves a direction
// unobservable.
Eigen::Matrix2d CramerRaoBound(const RssLikelihood& likelihood,
                               const Eigen::Vector2d& position_in_enu);

// An axis-aligned box in ENU.
struct EnuBox {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
  Eigen::Vector2d Size() const { return max - min; }
  Eigen::Vector2d Center() const { return 0.5 * (min + max); }
  // m^2, each side at least 1 m (a flat density over a degenerate box).
  double Area() const {
    return std::max(max.x() - min.x(), 1.0) * std::max(max.y() - min.y(), 1.0);
  }
};

// Where the phone can be: the intersection of the boxes around each heard
// cell's disc of radius range at (rss - sigmas * sigma), each at most
// `max_range_m`; their union when they do not intersect (inconsistent ranges).
EnuBox SearchBox(const RadioObservation& observation, const RadioContext& context, double sigmas,
                 double max_range_m);

}  // namespace bimodal
