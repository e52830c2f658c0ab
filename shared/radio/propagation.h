// Propagation models: the mean received power of a cell at a place, the
// spread of the shadowing about it, and the inverse (distance for a power).
// The simulator generates radio data with these models and the localizer
// positions with the very same ones, so both sides share one definition.
//
// Conventions: positions are ENU metres on flat ground (see cell.h); the
// receiver height is above that ground; powers in dBm, losses in dB; the link
// distance is 3D, between the antenna and the phone. Shadowing is log-normal:
// the received power in dBm is the mean plus N(0, sigma^2) (paper, 3.2).
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "shared/radio/cell.h"

namespace bimodal {

// Plausible model parameters: beyond these a value is a unit or sign
// mistake, and would overflow the models (10^(P0 / 10 n) with n -> 0).
inline constexpr double kMaxAbsPowerDbm = 200.0;  // P0 at 1 m, EIRP
inline constexpr double kMinPathLossExponent = 0.1;
inline constexpr double kMaxPathLossExponent = 10.0;
inline constexpr double kMaxShadowingSigmaDb = 30.0;

// A phone held in the hand (3GPP TR 38.901 takes 1.5 m for outdoor users).
inline constexpr double kDefaultReceiverHeightM = 1.5;

// The interface every model implements (log-distance here; COST-231 Hata and
// 3GPP TR 38.901 in empirical_models.h), so that the filter and the simulator never
// depend on which one is configured. Implementations are immutable and
// thread-safe.
class PropagationModel {
 public:
  virtual ~PropagationModel() = default;

  // A short stable name for logs and result files, e.g. "log-distance".
  virtual std::string_view name() const = 0;

  // Mean (over shadowing) received power in dBm from `cell` at a receiver at
  // `position_in_enu`, `receiver_height_m` above the ground.
  virtual double MeanRssDbm(const RadioCell& cell, const Eigen::Vector2d& position_in_enu,
                            double receiver_height_m) const = 0;

  // 1-sigma of the shadowing in dB on links from `cell`.
  virtual double ShadowingSigmaDb(const RadioCell& cell) const = 0;

  // The horizontal distance in metres from the mast at which the mean power
  // equals `rss_dbm`: the radius of the circle the paper's RSS method
  // intersects (3.2). The mean power falls monotonically with distance, so
  // this is well defined; 0 when `rss_dbm` is at or above the mean at the
  // foot of the mast.
  virtual double HorizontalDistanceM(const RadioCell& cell, double rss_dbm,
                                     double receiver_height_m) const = 0;
};

// The horizontal distance at which `model`'s mean power from `cell` equals
// `rss_dbm`, for models whose mean falls monotonically with distance: by
// bisection on log distance, to 1e-9 relative, between the foot of the mast
// (0 returned when `rss_dbm` is at or above the mean there) and
// `max_distance_m` (returned when `rss_dbm` is at or below the mean there).
// Models without a closed-form inverse implement HorizontalDistanceM with it.
double InvertMeanRss(const PropagationModel& model, const RadioCell& cell, double rss_dbm,
                     double receiver_height_m, double max_distance_m = 1.0e6);

struct LogDistanceOptions {
  // Defaults for cells whose table row lacks the value. P0 = 15 dBm at 1 m
  // and n = 3.5 give -90 dBm at 1 km, a typical urban GSM macro cell; n is
  // 2 in free space and 2.7-5 in cities (Rappaport 2002, table 4.2).
  double ref_power_dbm = 15.0;
  double path_loss_exponent = 3.5;
  // Shadowing 1-sigma for cells without their own; the paper's range is
  // 2.2-8.3 dB (3.2).
  double shadowing_sigma_db = 6.0;
  // The link distance is clamped below at this: the model is fitted at and
  // beyond the 1 m reference distance d0, and diverges at 0.
  double min_distance_m = 1.0;

  // Throws ConfigError naming the field.
  void Check() const;
};

// Log-distance path loss (Rappaport 2002, eq. 4.68), the model behind the
// paper's eq. 6:
//   P(d) = P0 - 10 n log10(d / d0),   d0 = 1 m,
// d = max(3D antenna-phone distance, min_distance_m), with P0 and n the
// cell's own where it has them. Antennas are taken as omnidirectional:
// azimuth and beamwidth are ignored (antenna patterns come with TR 38.901).
class LogDistanceModel final : public PropagationModel {
 public:
  // Throws ConfigError if `options` fail Check().
  explicit LogDistanceModel(const LogDistanceOptions& options = {});

  const LogDistanceOptions& options() const { return options_; }

  std::string_view name() const override { return "log-distance"; }
  double MeanRssDbm(const RadioCell& cell, const Eigen::Vector2d& position_in_enu,
                    double receiver_height_m) const override;
  double ShadowingSigmaDb(const RadioCell& cell) const override;
  double HorizontalDistanceM(const RadioCell& cell, double rss_dbm,
                             double receiver_height_m) const override;

  // P0 and n in effect for `cell` (its own, else the defaults).
  double RefPowerDbm(const RadioCell& cell) const;
  double PathLossExponent(const RadioCell& cell) const;

 private:
  LogDistanceOptions options_;
};

}  // namespace bimodal
