#include "localizer/radio_solve.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include <ceres/ceres.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace bimodal {
namespace {

// Share of the posterior the next pass's box keeps.
constexpr double kZoomMass = 0.999;

std::vector<Eigen::Vector2d> GridNodes(const EnuBox& box, int nodes) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(nodes) * nodes);
  const Eigen::Vector2d step = box.Size() / (nodes - 1);
  for (int row = 0; row < nodes; ++row) {
    for (int column = 0; column < nodes; ++column) {
      out.emplace_back(box.min + Eigen::Vector2d(column * step.x(), row * step.y()));
    }
  }
  return out;
}

// Node indices by weight, heaviest first, up to `mass` of the total.
std::vector<size_t> HeaviestNodes(const std::vector<double>& weights, double mass) {
  std::vector<size_t> order(weights.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return weights[a] > weights[b]; });
  double sum = 0.0;
  size_t count = 0;
  while (count < order.size() && sum < mass) sum += weights[order[count++]];
  order.resize(count);
  return order;
}

class ResidualFunctor {
 public:
  explicit ResidualFunctor(const Residuals2d& residuals) : residuals_(residuals) {}
  bool operator()(double const* const* parameters, double* out) const {
    const Eigen::VectorXd values = residuals_(Eigen::Vector2d(parameters[0][0], parameters[0][1]));
    if (!values.allFinite()) return false;
    std::copy(values.data(), values.data() + values.size(), out);
    return true;
  }

 private:
  const Residuals2d& residuals_;
};

}  // namespace

GridPosterior ComputeGridPosterior(const RssLikelihood& likelihood, EnuBox box,
                                   const RadioEstimatorOptions& options) {
  return ComputeGridPosterior(
      [&likelihood](const Eigen::Vector2d& x) { return likelihood.LogLikelihood(x); },
      std::move(box), options);
}

GridPosterior ComputeGridPosterior(const LogLikelihood2d& log_likelihood, EnuBox box,
                                   const RadioEstimatorOptions& options) {
  const int n = options.grid_nodes;
  GridPosterior posterior;
  for (int pass = 0; pass < options.max_grid_passes; ++pass) {
    // Square cells: the longer side sets the step.
    const double side_m = std::max({box.Size().x(), box.Size().y(), 1.0});
    box = EnuBox{box.Center() - Eigen::Vector2d::Constant(side_m / 2),
                 box.Center() + Eigen::Vector2d::Constant(side_m / 2)};
    posterior.nodes = GridNodes(box, n);
    posterior.step_m = side_m / (n - 1);
    posterior.passes = pass + 1;
    std::vector<double>& weights = posterior.weights;
    weights.resize(posterior.nodes.size());
    double best = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < weights.size(); ++i) {
      weights[i] = log_likelihood(posterior.nodes[i]);
      best = std::max(best, weights[i]);
    }
    double sum = 0.0;
    for (double& weight : weights) sum += (weight = std::exp(weight - best));
    for (double& weight : weights) weight /= sum;
    const std::vector<size_t> heaviest = HeaviestNodes(weights, kZoomMass);
    EnuBox held{posterior.nodes[heaviest[0]], posterior.nodes[heaviest[0]]};
    for (size_t index : heaviest) {
      held.min = held.min.cwiseMin(posterior.nodes[index]);
      held.max = held.max.cwiseMax(posterior.nodes[index]);
    }
    const Eigen::Vector2d margin = Eigen::Vector2d::Constant(posterior.step_m);
    held = EnuBox{held.min - margin, held.max + margin};
    posterior.mode = posterior.nodes[heaviest[0]];
    if (held.Size().maxCoeff() >= side_m / 4) break;
    box = held;
  }
  posterior.mean.setZero();
  for (size_t i = 0; i < posterior.nodes.size(); ++i) {
    posterior.mean += posterior.weights[i] * posterior.nodes[i];
  }
  return posterior;
}

RadioFix FixFromPosterior(const GridPosterior& posterior, const Eigen::Vector2d& estimate,
                          double coverage) {
  RadioFix fix;
  fix.position_in_enu = estimate;
  fix.covariance = Eigen::Matrix2d::Identity() * (posterior.step_m * posterior.step_m / 12.0);
  std::vector<std::pair<double, double>> by_distance;  // (distance, weight)
  by_distance.reserve(posterior.nodes.size());
  for (size_t i = 0; i < posterior.nodes.size(); ++i) {
    const Eigen::Vector2d offset = posterior.nodes[i] - estimate;
    fix.covariance += posterior.weights[i] * offset * offset.transpose();
    by_distance.emplace_back(offset.norm(), posterior.weights[i]);
  }
  std::sort(by_distance.begin(), by_distance.end());
  double mass = 0.0;
  fix.radius_m = by_distance.back().first;
  for (const auto& [distance_m, weight] : by_distance) {
    mass += weight;
    if (mass >= coverage) {
      fix.radius_m = distance_m;
      break;
    }
  }
  // The grid resolves the radius to half a step.
  fix.radius_m += 0.5 * posterior.step_m;
  fix.iterations = posterior.passes;
  return fix;
}

double CoverageQuantile(std::vector<double> values, double coverage) {
  std::sort(values.begin(), values.end());
  const size_t rank = static_cast<size_t>(std::ceil(coverage * static_cast<double>(values.size())));
  return values[std::clamp<size_t>(rank, 1, values.size()) - 1];
}

std::string WhyCoarse(const RadioObservation& observation, const RadioEstimatorOptions& options) {
  const size_t m = observation.links.size();
  if (m < 3) {
    return std::to_string(m) + (m == 1 ? " known cell" : " known cells") +
           " heard: the position is only known to lie in " +
           (m == 1 ? "a ring about the mast" : "the overlap of two rings");
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const RadioLink& link : observation.links) mean += link.cell->position_in_enu;
  mean /= static_cast<double>(m);
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const RadioLink& link : observation.links) {
    const Eigen::Vector2d offset = link.cell->position_in_enu - mean;
    scatter += offset * offset.transpose() / static_cast<double>(m);
  }
  const Eigen::Vector2d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter)
                                     .eigenvalues()
                                     .cwiseMax(0.0)
                                     .cwiseSqrt();
  if (spread(1) < options.min_cell_spread_m) {
    return "the " + std::to_string(m) + " known cells heard stand at one spot";
  }
  if (spread(0) < options.min_cell_spread_m) {
    return "the " + std::to_string(m) +
           " known cells heard stand on one line: the position is mirrored across it";
  }
  return "";
}

RadioFix CoarseFix(const RadioObservation& observation, const RadioContext& context,
                   const RadioEstimatorOptions& options, const std::string& reason) {
  const RssLikelihood likelihood(observation, context);
  const GridPosterior posterior = ComputeGridPosterior(
      likelihood, SearchBox(observation, context, options.search_sigmas, options.max_range_m),
      options);
  return CoarseFixFromPosterior(posterior, observation, options, reason);
}

RadioFix CoarseFixFromPosterior(const GridPosterior& posterior, const RadioObservation& observation,
                                const RadioEstimatorOptions& options, const std::string& reason) {
  RadioFix fix = FixFromPosterior(posterior, posterior.mean, options.coverage);
  fix.status = RadioStatus::kCoarse;
  fix.reason = reason + "; reporting the posterior's mean";
  fix.cells_used = static_cast<int>(observation.links.size());
  return fix;
}

LeastSquaresResult SolveLeastSquares2d(const Residuals2d& residuals, int num_residuals,
                                       const Eigen::Vector2d& start) {
  LeastSquaresResult result;
  double parameters[2] = {start.x(), start.y()};
  ceres::Problem problem;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<ResidualFunctor, ceres::CENTRAL>(
      new ResidualFunctor(residuals));
  cost->AddParameterBlock(2);
  cost->SetNumResiduals(num_residuals);
  problem.AddResidualBlock(cost, nullptr, parameters);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = 50;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.position = Eigen::Vector2d(parameters[0], parameters[1]);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  // The Jacobian at the solution, by central differences of 0.05 m.
  constexpr double kStepM = 0.05;
  result.jacobian.resize(num_residuals, 2);
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Vector2d step = Eigen::Vector2d::Zero();
    step(axis) = kStepM;
    result.jacobian.col(axis) =
        (residuals(result.position + step) - residuals(result.position - step)) / (2 * kStepM);
  }
  return result;
}

Eigen::Vector2d BestGridNode(const std::function<double(const Eigen::Vector2d&)>& cost,
                             const EnuBox& box, int nodes) {
  Eigen::Vector2d best_node = box.Center();
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& node : GridNodes(box, nodes)) {
    const double value = cost(node);
    if (value < best) {
      best = value;
      best_node = node;
    }
  }
  return best_node;
}

double VarianceFactor(const Eigen::VectorXd& residuals, const Eigen::MatrixXd& noise_covariance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(noise_covariance);
  const Eigen::VectorXd& values = eigen.eigenvalues();
  const double floor = 1e-9 * values.maxCoeff();
  const Eigen::VectorXd projected = eigen.eigenvectors().transpose() * residuals;
  double chi2 = 0.0;
  int rank = 0;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!(values(i) > floor)) continue;
    chi2 += projected(i) * projected(i) / values(i);
    ++rank;
  }
  if (rank <= 2) return 1.0;
  return std::max(1.0, chi2 / (rank - 2));
}

bool InBox(const EnuBox& box, const Eigen::Vector2d& position) {
  return (position.array() >= box.min.array()).all() && (position.array() <= box.max.array()).all();
}

std::optional<Eigen::Matrix2d> InverseInformation(const Eigen::MatrixXd& jacobian) {
  const Eigen::Matrix2d information = jacobian.transpose() * jacobian;
  if (!information.allFinite()) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(information);
  if (!(eigen.eigenvalues()(0) > 1e-12 * eigen.eigenvalues()(1))) return std::nullopt;
  return Eigen::Matrix2d(information.inverse());
}

RadioFix ModelBasedEstimator::EstimateFromCells(const RadioObservation& observation,
                                                const RadioContext& context) const {
  if (const std::string why = WhyCoarse(observation, options_); !why.empty()) {
    return CoarseFix(observation, context, options_, why);
  }
  return EstimatePoint(observation, context);
}

RadioFix SolveAndMakeFix(const LeastSquaresProblem& problem, const RadioObservation& observation,
                         const RadioContext& context, const RadioEstimatorOptions& options) {
  const EnuBox box = SearchBox(observation, context, options.search_sigmas, options.max_range_m);
  const Eigen::Vector2d start =
      BestGridNode([&](const Eigen::Vector2d& x) { return problem.residuals(x).squaredNorm(); },
                   box, options.start_grid_nodes);
  const LeastSquaresResult solved =
      SolveLeastSquares2d(problem.residuals, problem.num_residuals, start);
  const auto coarse = [&](const std::string& why) {
    return CoarseFix(observation, context, options, why);
  };
  if (!solved.position.allFinite() || !InBox(box, solved.position)) {
    return coarse("the least-squares point of the " + problem.what +
                  " lies outside the search area");
  }
  if (problem.check) {
    if (const std::string why = problem.check(solved.position); !why.empty()) return coarse(why);
  }
  const std::optional<Eigen::Matrix2d> bread = InverseInformation(solved.jacobian);
  if (!bread)
    return coarse("the " + problem.what + " leave a direction of the position unobservable");
  const Eigen::MatrixXd noise = problem.whitened_noise(solved.position);
  const Eigen::MatrixXd meat = solved.jacobian.transpose() * noise;
  RadioFix fix;
  fix.status = RadioStatus::kOk;
  fix.position_in_enu = solved.position;
  fix.covariance = *bread * (meat * meat.transpose()) * *bread *
                   VarianceFactor(problem.residuals(solved.position), noise * noise.transpose());
  fix.covariance = 0.5 * (fix.covariance + fix.covariance.transpose()).eval();
  fix.radius_m = CircularRadius(fix.covariance, options.coverage);
  if (!(fix.radius_m <= box.Size().norm())) {
    return coarse("the uncertainty of the " + problem.what + "' point exceeds the search area");
  }
  fix.cells_used = static_cast<int>(observation.links.size());
  fix.iterations = solved.iterations;
  return fix;
}

}  // namespace bimodal
