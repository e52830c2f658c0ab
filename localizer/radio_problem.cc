#include "localizer/radio_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace bimodal {

CellIndex::CellIndex(const std::vector<RadioCell>& cells) {
  for (const RadioCell& cell : cells) by_id_.emplace(cell.cell_id, &cell);
}

const RadioCell* CellIndex::Find(const std::string& cell_id) const {
  const auto it = by_id_.find(cell_id);
  return it == by_id_.end() ? nullptr : it->second;
}

RadioObservation Observe(const Report& report, const CellIndex& index) {
  RadioObservation observation;
  observation.cells_heard = static_cast<int>(report.cells.size());
  for (const CellMeasurement& measurement : report.cells) {
    const RadioCell* cell = index.Find(measurement.cell_id);
    if (cell == nullptr) {
      observation.unknown_cell_ids.push_back(measurement.cell_id);
    } else {
      observation.links.push_back({cell, measurement.rss_dbm});
    }
  }
  std::stable_sort(observation.links.begin(), observation.links.end(),
                   [](const RadioLink& a, const RadioLink& b) { return a.rss_dbm > b.rss_dbm; });
  return observation;
}

double LinkSigmaDb(const RadioContext& context, const RadioCell& cell) {
  return std::max(context.model->ShadowingSigmaDb(cell), 0.5);
}

double MedianRangeM(const RadioContext& context, const RadioCell& cell, double rss_dbm) {
  const double horizontal_m =
      context.model->HorizontalDistanceM(cell, rss_dbm, context.receiver_height_m);
  return std::max(std::hypot(horizontal_m, cell.height_m - context.receiver_height_m), kMinRangeM);
}

double RangeAtSigmas(const RadioContext& context, const RadioLink& link, double sigmas,
                     double max_range_m) {
  const double weakest_dbm = link.rss_dbm - sigmas * LinkSigmaDb(context, *link.cell);
  const double range_m =
      context.model->HorizontalDistanceM(*link.cell, weakest_dbm, context.receiver_height_m);
  return std::clamp(range_m, std::min(10.0, max_range_m), max_range_m);
}

double LinkDistanceM(const RadioContext& context, const RadioCell& cell,
                     const Eigen::Vector2d& position_in_enu) {
  return std::hypot((position_in_enu - cell.position_in_enu).norm(),
                    cell.height_m - context.receiver_height_m);
}

double LocalExponent(const RadioContext& context, const RadioCell& cell, double distance_m) {
  // Mean power at horizontal offsets giving 3D distances d / 1.05 and d * 1.05.
  const double height_m = cell.height_m - context.receiver_height_m;
  const auto mean_at = [&](double link_m) {
    const double horizontal_m = std::sqrt(std::max(0.0, link_m * link_m - height_m * height_m));
    return context.model->MeanRssDbm(
        cell, cell.position_in_enu + Eigen::Vector2d(horizontal_m, 0.0), context.receiver_height_m);
  };
  const double factor = 1.05;
  const double near_m = std::max({distance_m / factor, std::abs(height_m), kMinRangeM});
  const double far_m = std::max(distance_m * factor, near_m * factor);
  const double slope = (mean_at(near_m) - mean_at(far_m)) / (10.0 * std::log10(far_m / near_m));
  // NaN (a model gone non-finite) is floored too.
  return slope > 1.0 ? slope : 1.0;
}

RssLikelihood::RssLikelihood(const RadioObservation& observation, const RadioContext& context)
    : links_(observation.links), context_(context) {
  const int m = static_cast<int>(links_.size());
  rss_dbm_.resize(m);
  Eigen::VectorXd sigma(m);
  for (int i = 0; i < m; ++i) {
    rss_dbm_(i) = links_[i].rss_dbm;
    sigma(i) = LinkSigmaDb(context, *links_[i].cell);
  }
  const double rho = context.shadowing_correlation;
  covariance_ = rho * sigma * sigma.transpose();
  covariance_.diagonal() += (1.0 - rho) * sigma.cwiseProduct(sigma);
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance_);
  const Eigen::MatrixXd lower = llt.matrixL();
  inverse_sqrt_ = lower.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(m, m));
  const double log_det = 2.0 * lower.diagonal().array().log().sum();
  log_normaliser_ = -0.5 * (log_det + m * std::log(2.0 * M_PI));
}

Eigen::VectorXd RssLikelihood::Means(const Eigen::Vector2d& position_in_enu) const {
  Eigen::VectorXd means(size());
  for (int i = 0; i < size(); ++i) {
    means(i) =
        context_.model->MeanRssDbm(*links_[i].cell, position_in_enu, context_.receiver_height_m);
  }
  return means;
}

Eigen::VectorXd RssLikelihood::WhitenedResiduals(const Eigen::Vector2d& position_in_enu) const {
  return inverse_sqrt_ * (rss_dbm_ - Means(position_in_enu));
}

double RssLikelihood::LogLikelihood(const Eigen::Vector2d& position_in_enu) const {
  return log_normaliser_ - 0.5 * WhitenedResiduals(position_in_enu).squaredNorm();
}

Eigen::MatrixXd RssLikelihood::MeanJacobian(const Eigen::Vector2d& position_in_enu) const {
  constexpr double kStepM = 0.5;
  Eigen::MatrixXd jacobian(size(), 2);
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Vector2d step = Eigen::Vector2d::Zero();
    step(axis) = kStepM;
    jacobian.col(axis) =
        (Means(position_in_enu + step) - Means(position_in_enu - step)) / (2.0 * kStepM);
  }
  return jacobian;
}

Eigen::Matrix2d CramerRaoBound(const RssLikelihood& likelihood,
                               const Eigen::Vector2d& position_in_enu) {
  const Eigen::MatrixXd jacobian = likelihood.MeanJacobian(position_in_enu);
  const Eigen::Matrix2d information =
      jacobian.transpose() * likelihood.covariance().ldlt().solve(jacobian);
  // Relative to the larger eigenvalue, so a direction with no information
  // (all cells on one line through the phone) is caught, not inverted.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(information);
  if (!information.allFinite() || !(eigen.eigenvalues()(0) > 1e-12 * eigen.eigenvalues()(1))) {
    return Eigen::Matrix2d::Constant(std::numeric_limits<double>::infinity());
  }
  return information.inverse();
}

EnuBox SearchBox(const RadioObservation& observation, const RadioContext& context, double sigmas,
                 double max_range_m) {
  EnuBox intersection{Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity()),
                      Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity())};
  EnuBox all{intersection.max, intersection.min};
  for (const RadioLink& link : observation.links) {
    const RadioCell& cell = *link.cell;
    const Eigen::Vector2d reach =
        Eigen::Vector2d::Constant(RangeAtSigmas(context, link, sigmas, max_range_m));
    intersection.min = intersection.min.cwiseMax(cell.position_in_enu - reach);
    intersection.max = intersection.max.cwiseMin(cell.position_in_enu + reach);
    all.min = all.min.cwiseMin(cell.position_in_enu - reach);
    all.max = all.max.cwiseMax(cell.position_in_enu + reach);
  }
  if ((intersection.max.array() > intersection.min.array()).all()) return intersection;
  return all;
}

}  // namespace bimodal
