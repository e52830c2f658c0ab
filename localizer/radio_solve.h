// What the radio estimators share: the grid posterior (maximum likelihood,
// and the coarse answer of every model-based estimator), a 2-parameter
// least-squares solve with Ceres, a grid search for robust starts, and the
// checks that decide whether a report can give a point at all.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "localizer/radio_estimators.h"
#include "localizer/radio_problem.h"

namespace bimodal {

// The posterior of position on a grid over a box, under a flat prior.
struct GridPosterior {
  std::vector<Eigen::Vector2d> nodes;
  std::vector<double> weights;  // sum to 1
  double step_m = 0.0;
  int passes = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d mode = Eigen::Vector2d::Zero();  // the heaviest node
};

// Grid passes over `box`, each zooming onto the box that holds 99.9% of the
// previous pass's mass (grown by a step), until that box spans at least a
// quarter of the grid or the passes run out.
// Any log-likelihood (up to a constant) of a position.
using LogLikelihood2d = std::function<double(const Eigen::Vector2d&)>;
GridPosterior ComputeGridPosterior(const LogLikelihood2d& log_likelihood, EnuBox box,
                                   const RadioEstimatorOptions& options);
GridPosterior ComputeGridPosterior(const RssLikelihood& likelihood, EnuBox box,
                                   const RadioEstimatorOptions& options);

// A fix at `estimate` from the posterior: the covariance is the posterior's
// second moment about `estimate` (plus the grid's own step^2 / 12), the
// radius the smallest circle about `estimate` holding `coverage` of the mass.
RadioFix FixFromPosterior(const GridPosterior& posterior, const Eigen::Vector2d& estimate,
                          double coverage);

// The `coverage` quantile of `values` by nearest rank (the ceil(coverage n)-th
// smallest): the radius holding `coverage` of equally weighted errors or
// particles. `values` must not be empty.
double CoverageQuantile(std::vector<double> values, double coverage);

// Why `observation` cannot fix a point (fewer than three cells, masts on a
// line or at one spot), or empty when it can.
std::string WhyCoarse(const RadioObservation& observation, const RadioEstimatorOptions& options);

// The coarse answer of a model-based estimator: the posterior's mean and the
// radius about it, status kCoarse and `reason`.
// The same from a posterior already computed over the search area.
RadioFix CoarseFixFromPosterior(const GridPosterior& posterior, const RadioObservation& observation,
                                const RadioEstimatorOptions& options, const std::string& reason);
RadioFix CoarseFix(const RadioObservation& observation, const RadioContext& context,
                   const RadioEstimatorOptions& options, const std::string& reason);

using Residuals2d = std::function<Eigen::VectorXd(const Eigen::Vector2d&)>;

struct LeastSquaresResult {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  Eigen::MatrixXd jacobian;  // of the residuals at `position`, num_residuals x 2
  int iterations = 0;
  bool converged = false;
};

// Minimises |residuals(x)|^2 from `start` (Ceres, Levenberg-Marquardt,
// central numeric derivatives).
LeastSquaresResult SolveLeastSquares2d(const Residuals2d& residuals, int num_residuals,
                                       const Eigen::Vector2d& start);

// The node of an n x n grid over `box` where `cost` is least.
Eigen::Vector2d BestGridNode(const std::function<double(const Eigen::Vector2d&)>& cost,
                             const EnuBox& box, int nodes);

// The a-posteriori variance factor of a least-squares fit: max(1, r^T Q^+ r
// / (rank Q - 2)) for the residuals r at the solution and Q the covariance of
// their noise (pseudo-inverse: the circles' residuals are differences of
// m ranges, rank m - 1); 1 without degrees of freedom. A fit worse than its
// model promises (strong cells heard because their shadowing was strong,
// quantisation, saturation) widens its covariance; a better one does not
// shrink it.
double VarianceFactor(const Eigen::VectorXd& residuals, const Eigen::MatrixXd& noise_covariance);

// Whether `position` lies in `box` (the search area, the estimators' prior).
bool InBox(const EnuBox& box, const Eigen::Vector2d& position);

// (J^T J)^-1 for whitened residuals; nullopt when singular or not finite.
std::optional<Eigen::Matrix2d> InverseInformation(const Eigen::MatrixXd& jacobian);

// A least-squares estimator (wnls, circles) as SolveAndMakeFix takes it.
struct LeastSquaresProblem {
  Residuals2d residuals;  // whitened by the estimator's weights
  int num_residuals = 0;
  // N(x) with Cov(whitened residuals' noise) = N N^T at the solution x: the
  // sandwich's meat when the weights are not the noise's inverse covariance.
  std::function<Eigen::MatrixXd(const Eigen::Vector2d&)> whitened_noise;
  // A reason why the point at x is not to be trusted, or empty.
  std::function<std::string(const Eigen::Vector2d&)> check;
  std::string what;  // "ranges" or "circles", for the reasons
};

// Solves `problem` from the best node of a grid over the search area and
// makes the fix: the covariance is the sandwich (J^T J)^-1 J^T N N^T J
// (J^T J)^-1 times the a-posteriori variance factor. The fix is the coarse
// posterior instead (with the reason) when the point leaves the search area,
// fails `check`, leaves a direction unobservable, or its radius exceeds the
// search area's diagonal (the fit knows less than the prior).
RadioFix SolveAndMakeFix(const LeastSquaresProblem& problem, const RadioObservation& observation,
                         const RadioContext& context, const RadioEstimatorOptions& options);

// What the model-based estimators (ml, wnls, circles) share: their options,
// and the coarse posterior whenever the report cannot give a point.
class ModelBasedEstimator : public RadioEstimator {
 public:
  explicit ModelBasedEstimator(const RadioEstimatorOptions& options) : options_(options) {}

 protected:
  const RadioEstimatorOptions& options() const { return options_; }
  RadioFix EstimateFromCells(const RadioObservation& observation,
                             const RadioContext& context) const final;
  // The fix from a report that can give a point (WhyCoarse is empty).
  virtual RadioFix EstimatePoint(const RadioObservation& observation,
                                 const RadioContext& context) const = 0;

 private:
  RadioEstimatorOptions options_;
};

// The estimators of radio_least_squares.cc and radio_circles.cc (for
// MakeRadioEstimator).
std::unique_ptr<RadioEstimator> MakeLeastSquaresEstimator(const RadioEstimatorOptions& options);
std::unique_ptr<RadioEstimator> MakeCirclesEstimator(const RadioEstimatorOptions& options);

}  // namespace bimodal
