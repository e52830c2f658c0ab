// Weighted non-linear least squares on ranges: each power gives the median
// range d_i at which the model's mean equals it; the position minimises
// r^T Sigma_d^-1 r, r_i = |x - c_i|_3D - d_i. To first order the range error
// is d ln(10) e_i / (10 n_i) for a shadowing error e_i (dB) at the true
// distance d, so Sigma_d = D Sigma D with D = diag(d ln 10 / (10 n_i)) and
// Sigma the powers' covariance (correlated by rho): generalised least
// squares. The weights take D at the measured ranges (weights at the
// estimate let the cost flatten far from all cells, and the solver escape
// there); the covariance is the sandwich with D at the estimate, since
// weights from the measured ranges trust the ranges that shadowing made
// short, and (J^T W J)^-1 alone under-covers (measured: 88% instead of 95%
// at the test point).
#include <cmath>

#include <Eigen/Cholesky>

#include "localizer/radio_solve.h"

namespace bimodal {
namespace {

class LeastSquaresEstimator final : public ModelBasedEstimator {
 public:
  using ModelBasedEstimator::ModelBasedEstimator;
  RadioMethod method() const override { return RadioMethod::kLeastSquares; }

 protected:
  RadioFix EstimatePoint(const RadioObservation& observation,
                         const RadioContext& context) const override {
    const RssLikelihood likelihood(observation, context);
    const int m = likelihood.size();
    Eigen::VectorXd ranges(m);
    Eigen::VectorXd per_db(m);  // relative range error per dB of shadowing
    for (int i = 0; i < m; ++i) {
      const RadioLink& link = observation.links[i];
      ranges(i) = MedianRangeM(context, *link.cell, link.rss_dbm);
      per_db(i) = std::log(10.0) / (10.0 * LocalExponent(context, *link.cell, ranges(i)));
    }
    // W^-1 = Sigma_d = D L L^T D, so W^1/2 r = L^-1 D^-1 r.
    const Eigen::MatrixXd lower = likelihood.covariance().llt().matrixL();
    const Eigen::VectorXd scale = ranges.cwiseProduct(per_db);  // D at the measured ranges
    const auto whiten = [lower, scale](const Eigen::MatrixXd& values) {
      return Eigen::MatrixXd(
          lower.triangularView<Eigen::Lower>().solve(scale.cwiseInverse().asDiagonal() * values));
    };
    LeastSquaresProblem problem;
    problem.what = "ranges";
    problem.num_residuals = m;
    problem.residuals = [&](const Eigen::Vector2d& x) {
      Eigen::VectorXd r(m);
      for (int i = 0; i < m; ++i) {
        r(i) = LinkDistanceM(context, *observation.links[i].cell, x) - ranges(i);
      }
      return Eigen::VectorXd(whiten(r));
    };
    // The ranges' noise at the estimate, whitened like the residuals.
    problem.whitened_noise = [&](const Eigen::Vector2d& x) {
      Eigen::VectorXd noise_scale(m);
      for (int i = 0; i < m; ++i) {
        noise_scale(i) = LinkDistanceM(context, *observation.links[i].cell, x) * per_db(i);
      }
      return whiten(noise_scale.asDiagonal() * lower);
    };
    return SolveAndMakeFix(problem, observation, context, options());
  }
};

}  // namespace

std::unique_ptr<RadioEstimator> MakeLeastSquaresEstimator(const RadioEstimatorOptions& options) {
  return std::make_unique<LeastSquaresEstimator>(options);
}

}  // namespace bimodal
