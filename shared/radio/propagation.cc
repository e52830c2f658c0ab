#include "shared/radio/propagation.h"

#include <algorithm>
#include <cmath>

#include "shared/util/error.h"

namespace bimodal {

void LogDistanceOptions::Check() const {
  CheckOption(std::isfinite(ref_power_dbm), "LogDistanceOptions.ref_power_dbm must be finite");
  CheckOption(std::isfinite(path_loss_exponent) && path_loss_exponent > 0.0,
              "LogDistanceOptions.path_loss_exponent must be finite and > 0");
  CheckOption(std::isfinite(shadowing_sigma_db) && shadowing_sigma_db >= 0.0,
              "LogDistanceOptions.shadowing_sigma_db must be finite and >= 0");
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
