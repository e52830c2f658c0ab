#include "shared/radio/propagation.h"

#include <algorithm>
#include <cmath>

#include "shared/util/error.h"

namespace bimodal {

double InvertMeanRss(const PropagationModel& model, const RadioCell& cell, double rss_dbm,
                     double receiver_height_m, double max_distance_m) {
  const auto mean_at = [&](double horizontal_m) {
    return model.MeanRssDbm(cell, cell.position_in_enu + Eigen::Vector2d(horizontal_m, 0.0),
                            receiver_height_m);
  };
  if (!(rss_dbm < mean_at(0.0))) return 0.0;
  if (!(rss_dbm > mean_at(max_distance_m))) return max_distance_m;
  // Bisection on log(1 + d): the mean may be flat near the mast (clamps),
  // and log spacing resolves both 1 m and 100 km ranges in ~60 steps.
  double low = 0.0;
  double high = std::log1p(max_distance_m);
  for (int i = 0; i < 200 && high - low > 1e-9 * high; ++i) {
    const double middle = 0.5 * (low + high);
    if (mean_at(std::expm1(middle)) > rss_dbm) {
      low = middle;
    } else {
      high = middle;
    }
  }
  return std::expm1(0.5 * (low + high));
}

void LogDistanceOptions::Check() const {
  CheckOption(std::abs(ref_power_dbm) <= kMaxAbsPowerDbm,
              "LogDistanceOptions.ref_power_dbm must be in [-200, 200] dBm");
  CheckOption(
      path_loss_exponent >= kMinPathLossExponent && path_loss_exponent <= kMaxPathLossExponent,
      "LogDistanceOptions.path_loss_exponent must be in [0.1, 10]");
  CheckOption(shadowing_sigma_db >= 0.0 && shadowing_sigma_db <= kMaxShadowingSigmaDb,
              "LogDistanceOptions.shadowing_sigma_db must be in [0, 30] dB");
  CheckOption(std::isfinite(min_distance_m) && min_distance_m > 0.0,
              "LogDistanceOptions.min_distance_m must be finite and > 0");
}

LogDistanceModel::LogDistanceModel(const LogDistanceOptions& options) : options_(options) {
  options_.Check();
}

double LogDistanceModel::RefPowerDbm(const RadioCell& cell) const {
  return cell.ref_power_dbm.value_or(options_.ref_power_dbm);
}

double LogDistanceModel::PathLossExponent(const RadioCell& cell) const {
  return cell.path_loss_exponent.value_or(options_.path_loss_exponent);
}

double LogDistanceModel::MeanRssDbm(const RadioCell& cell, const Eigen::Vector2d& position_in_enu,
                                    double receiver_height_m) const {
  const double horizontal_m = (position_in_enu - cell.position_in_enu).norm();
  const double distance_m = std::max(std::hypot(horizontal_m, cell.height_m - receiver_height_m),
                                     options_.min_distance_m);
  // d0 = 1 m, so log10(d / d0) = log10(d).
  return RefPowerDbm(cell) - 10.0 * PathLossExponent(cell) * std::log10(distance_m);
}

double LogDistanceModel::ShadowingSigmaDb(const RadioCell& cell) const {
  return cell.shadowing_sigma_db.value_or(options_.shadowing_sigma_db);
}

double LogDistanceModel::HorizontalDistanceM(const RadioCell& cell, double rss_dbm,
                                             double receiver_height_m) const {
  const double distance_m =
      std::pow(10.0, (RefPowerDbm(cell) - rss_dbm) / (10.0 * PathLossExponent(cell)));
  // Within max(height difference, min distance) of the antenna the mean power
  // is at its maximum (the foot of the mast, or the clamp): no circle.
  const double height_difference_m = std::abs(cell.height_m - receiver_height_m);
  if (!(distance_m > std::max(height_difference_m, options_.min_distance_m))) return 0.0;
  return std::sqrt((distance_m - height_difference_m) * (distance_m + height_difference_m));
}

}  // namespace bimodal
