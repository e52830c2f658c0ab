#include "shared/radio/empirical_models.h"

#include <algorithm>
#include <cmath>

#include "shared/util/error.h"

namespace bimodal {
namespace {

// Cost231HataModel clamps (see the header for why).
constexpr double kHataMinAntennaHeightM = 1.0;
constexpr double kHataMaxAntennaHeightM = 1000.0;
constexpr double kHataMinReceiverHeightM = 1.0;
// Hata's constants apply below this, COST-231's from it on.
constexpr double kCost231MinFrequencyMhz = 1500.0;
// Hata's large-city a(hm) switches form here.
constexpr double kHataLargeCityHighFrequencyMhz = 400.0;

// TR 38.901 constants: c as the table's note 1 takes it, the effective
// environment height hE, the clamp of h - hE, and the d2D below which the
// value at 10 m is used.
constexpr double kSpeedOfLightMPerS = 3.0e8;
constexpr double kEnvironmentHeightM = 1.0;
constexpr double kMinEffectiveHeightM = 0.01;
constexpr double kTr38901MinHorizontalM = 10.0;

// A cell's frequency clamped into [low, high]; a NaN counts as absent.
double CellFrequencyMhz(const RadioCell& cell, double default_mhz, double low_mhz,
                        double high_mhz) {
  if (!cell.frequency_mhz.has_value() || std::isnan(*cell.frequency_mhz)) return default_mhz;
  return std::clamp(*cell.frequency_mhz, low_mhz, high_mhz);
}

// Hata's receiver-height correction a(hm) in dB.
double HataReceiverCorrectionDb(double frequency_mhz, double receiver_height_m, bool large_city) {
  const double hm = std::max(receiver_height_m, kHataMinReceiverHeightM);
  const double log_f = std::log10(frequency_mhz);
  if (!large_city) return (1.1 * log_f - 0.7) * hm - (1.56 * log_f - 0.8);
  if (frequency_mhz >= kHataLargeCityHighFrequencyMhz) {
    const double x = std::log10(11.75 * hm);
    return 3.2 * x * x - 4.97;
  }
  const double x = std::log10(1.54 * hm);
  return 8.29 * x * x - 1.1;
}

}  // namespace

// ---------------------------------------------------------------- COST-231 Hata

void Cost231HataOptions::Check() const {
  CheckOption(std::abs(eirp_dbm) <= kMaxAbsPowerDbm,
              "Cost231HataOptions.eirp_dbm must be in [-200, 200] dBm");
  CheckOption(std::isfinite(frequency_mhz) && frequency_mhz > 0.0 &&
                  frequency_mhz <= Cost231HataModel::kMaxFrequencyMhz,
              "Cost231HataOptions.frequency_mhz must be finite and in (0, 6000]");
  CheckOption(shadowing_sigma_db >= 0.0 && shadowing_sigma_db <= kMaxShadowingSigmaDb,
              "Cost231HataOptions.shadowing_sigma_db must be in [0, 30] dB");
  CheckOption(std::isfinite(min_distance_m) && min_distance_m > 0.0,
              "Cost231HataOptions.min_distance_m must be finite and > 0");
}

Cost231HataModel::Cost231HataModel(const Cost231HataOptions& options) : options_(options) {
  options_.Check();
}

double Cost231HataModel::EirpDbm(const RadioCell& cell) const {
  return cell.eirp_dbm.value_or(options_.eirp_dbm);
}

double Cost231HataModel::FrequencyMhz(const RadioCell& cell) const {
  return CellFrequencyMhz(cell, options_.frequency_mhz, kMinCellFrequencyMhz, kMaxFrequencyMhz);
}

Cost231HataModel::LossLine Cost231HataModel::Line(const RadioCell& cell,
                                                  double receiver_height_m) const {
  const double f = FrequencyMhz(cell);
  const double hb = std::clamp(cell.height_m, kHataMinAntennaHeightM, kHataMaxAntennaHeightM);
  const bool cost231 = f >= kCost231MinFrequencyMhz;
  const double a = cost231 ? 46.3 : 69.55;
  const double b = cost231 ? 33.9 : 26.16;
  const double cm = cost231 && options_.metropolitan ? 3.0 : 0.0;
  // COST-231 keeps the medium-city a(hm) in metropolitan centres (its Cm
  // carries the difference); Hata has a large-city form of his own.
  const double a_hm =
      HataReceiverCorrectionDb(f, receiver_height_m, !cost231 && options_.metropolitan);
  const double log_hb = std::log10(hb);
  return {a + b * std::log10(f) - 13.82 * log_hb - a_hm + cm, 44.9 - 6.55 * log_hb};
}

double Cost231HataModel::PathLossDb(const RadioCell& cell, double horizontal_m,
                                    double receiver_height_m) const {
  const double distance_m = std::max(std::hypot(horizontal_m, cell.height_m - receiver_height_m),
                                     options_.min_distance_m);
  const LossLine line = Line(cell, receiver_height_m);
  return line.at_1km_db + line.per_decade_db * std::log10(distance_m / 1000.0);
}

double Cost231HataModel::MeanRssDbm(const RadioCell& cell, const Eigen::Vector2d& position_in_enu,
                                    double receiver_height_m) const {
  const double horizontal_m = (position_in_enu - cell.position_in_enu).norm();
  return EirpDbm(cell) - PathLossDb(cell, horizontal_m, receiver_height_m);
}

double Cost231HataModel::ShadowingSigmaDb(const RadioCell& cell) const {
  return cell.shadowing_sigma_db.value_or(options_.shadowing_sigma_db);
}

double Cost231HataModel::HorizontalDistanceM(const RadioCell& cell, double rss_dbm,
                                             double receiver_height_m) const {
  const LossLine line = Line(cell, receiver_height_m);
  const double loss_db = EirpDbm(cell) - rss_dbm;
  const double distance_m =
      1000.0 * std::pow(10.0, (loss_db - line.at_1km_db) / line.per_decade_db);
  // Within max(height difference, min distance) of the antenna the mean is
  // at its maximum (the foot of the mast, or the clamp): no circle.
  const double height_difference_m = std::abs(cell.height_m - receiver_height_m);
  if (!(distance_m > std::max(height_difference_m, options_.min_distance_m))) return 0.0;
  return std::sqrt((distance_m - height_difference_m) * (distance_m + height_difference_m));
}

// ---------------------------------------------------------------- TR 38.901

void Tr38901Options::Check() const {
  CheckOption(scenario == Tr38901Scenario::kUma || scenario == Tr38901Scenario::kUmi,
              "Tr38901Options.scenario must be kUma or kUmi");
  CheckOption(condition == LineOfSight::kLos || condition == LineOfSight::kNlos,
              "Tr38901Options.condition must be kLos or kNlos");
  CheckOption(std::abs(eirp_dbm) <= kMaxAbsPowerDbm,
              "Tr38901Options.eirp_dbm must be in [-200, 200] dBm");
  CheckOption(std::isfinite(frequency_mhz) && frequency_mhz >= Tr38901Model::kMinFrequencyMhz &&
                  frequency_mhz <= Tr38901Model::kMaxFrequencyMhz,
              "Tr38901Options.frequency_mhz must be in [500, 100000] (0.5-100 GHz)");
  CheckOption(!shadowing_sigma_db.has_value() ||
                  (*shadowing_sigma_db >= 0.0 && *shadowing_sigma_db <= kMaxShadowingSigmaDb),
              "Tr38901Options.shadowing_sigma_db must be in [0, 30] dB when set");
}

Tr38901Model::Tr38901Model(const Tr38901Options& options) : options_(options) { options_.Check(); }

std::string_view Tr38901Model::name() const {
  const bool los = options_.condition == LineOfSight::kLos;
  if (options_.scenario == Tr38901Scenario::kUma) {
    return los ? "3gpp-38.901-uma-los" : "3gpp-38.901-uma-nlos";
  }
  return los ? "3gpp-38.901-umi-los" : "3gpp-38.901-umi-nlos";
}

double Tr38901Model::EirpDbm(const RadioCell& cell) const {
  return cell.eirp_dbm.value_or(options_.eirp_dbm);
}

double Tr38901Model::FrequencyMhz(const RadioCell& cell) const {
  return CellFrequencyMhz(cell, options_.frequency_mhz, kMinFrequencyMhz, kMaxFrequencyMhz);
}

double Tr38901Model::BreakpointDistanceM(double antenna_height_m, double receiver_height_m,
                                         double frequency_mhz) {
  const double effective_bs_m =
      std::max(antenna_height_m - kEnvironmentHeightM, kMinEffectiveHeightM);
  const double effective_ut_m =
      std::max(receiver_height_m - kEnvironmentHeightM, kMinEffectiveHeightM);
  return 4.0 * effective_bs_m * effective_ut_m * (frequency_mhz * 1.0e6) / kSpeedOfLightMPerS;
}

double Tr38901Model::LosPathLossDb(double d3d_m, double antenna_height_m, double receiver_height_m,
                                   double fc_ghz) const {
  const double breakpoint_m =
      BreakpointDistanceM(antenna_height_m, receiver_height_m, 1000.0 * fc_ghz);
  const double height_difference_m = antenna_height_m - receiver_height_m;
  const double log_d3d = std::log10(d3d_m);
  const double log_fc = std::log10(fc_ghz);
  const double log_breakpoint =
      std::log10(breakpoint_m * breakpoint_m + height_difference_m * height_difference_m);
  // max(PL1, PL2) is the table's switch at d2D = d'BP (the header says why).
  if (options_.scenario == Tr38901Scenario::kUma) {
    return std::max(28.0 + 22.0 * log_d3d + 20.0 * log_fc,
                    28.0 + 40.0 * log_d3d + 20.0 * log_fc - 9.0 * log_breakpoint);
  }
  return std::max(32.4 + 21.0 * log_d3d + 20.0 * log_fc,
                  32.4 + 40.0 * log_d3d + 20.0 * log_fc - 9.5 * log_breakpoint);
}

double Tr38901Model::PathLossDb(const RadioCell& cell, double horizontal_m,
                                double receiver_height_m) const {
  const double fc_ghz = FrequencyMhz(cell) / 1000.0;
  const double d2d_m = std::max(horizontal_m, kTr38901MinHorizontalM);
  const double d3d_m = std::hypot(d2d_m, cell.height_m - receiver_height_m);
  const double los_db = LosPathLossDb(d3d_m, cell.height_m, receiver_height_m, fc_ghz);
  if (options_.condition == LineOfSight::kLos) return los_db;
  const double log_d3d = std::log10(d3d_m);
  const double log_fc = std::log10(fc_ghz);
  const double nlos_db =
      options_.scenario == Tr38901Scenario::kUma
          ? 13.54 + 39.08 * log_d3d + 20.0 * log_fc - 0.6 * (receiver_height_m - 1.5)
          : 35.3 * log_d3d + 22.4 + 21.3 * log_fc - 0.3 * (receiver_height_m - 1.5);
  // The TR's NLOS loss is never below the LOS loss at the same place.
  return std::max(los_db, nlos_db);
}

double Tr38901Model::MeanRssDbm(const RadioCell& cell, const Eigen::Vector2d& position_in_enu,
                                double receiver_height_m) const {
  const double horizontal_m = (position_in_enu - cell.position_in_enu).norm();
  return EirpDbm(cell) - PathLossDb(cell, horizontal_m, receiver_height_m);
}

double Tr38901Model::ShadowingSigmaDb(const RadioCell& cell) const {
  if (cell.shadowing_sigma_db.has_value()) return *cell.shadowing_sigma_db;
  if (options_.shadowing_sigma_db.has_value()) return *options_.shadowing_sigma_db;
  // sigma_SF of Table 7.4.1-1.
  if (options_.condition == LineOfSight::kLos) return 4.0;
  return options_.scenario == Tr38901Scenario::kUma ? 6.0 : 7.82;
}

double Tr38901Model::HorizontalDistanceM(const RadioCell& cell, double rss_dbm,
                                         double receiver_height_m) const {
  return InvertMeanRss(*this, cell, rss_dbm, receiver_height_m);
}

double Tr38901Model::LosProbability(Tr38901Scenario scenario, double d2d_m,
                                    double receiver_height_m) {
  if (!(d2d_m > 18.0)) return 1.0;
  const double near = 18.0 / d2d_m;
  if (scenario == Tr38901Scenario::kUmi) return near + std::exp(-d2d_m / 36.0) * (1.0 - near);
  const double base = near + std::exp(-d2d_m / 63.0) * (1.0 - near);
  const double h_ut = std::min(receiver_height_m, 23.0);
  const double c_prime = h_ut <= 13.0 ? 0.0 : std::pow((h_ut - 13.0) / 10.0, 1.5);
  const double scaled = d2d_m / 100.0;
  const double boost = 1.0 + c_prime * 1.25 * scaled * scaled * scaled * std::exp(-d2d_m / 150.0);
  return std::min(1.0, base * boost);
}

}  // namespace bimodal
