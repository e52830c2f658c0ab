// Empirical path-loss models behind PropagationModel (propagation.h): the
// COST-231 extension of the Okumura-Hata model, and the 3GPP TR 38.901
// urban macro (UMa) and urban micro street-canyon (UMi) models.
//
// Both derive the mean power from a link budget rather than from a fitted
// reference power: received power = EIRP - path loss, with a 0 dBi phone
// antenna. EIRP and carrier frequency are the cell's own where it has them
// (cell.h), else the options' defaults. Distances follow propagation.h:
// d2D is the horizontal mast-phone distance, d3D = sqrt(d2D^2 + (hBS - hUT)^2)
// with hBS the cell's antenna height and hUT the receiver height. Antennas
// are taken as omnidirectional: azimuth and beamwidth are ignored.
//
// Outside the ranges the models were fitted on, the formulas are extrapolated
// (documented per model); only the values that would make them undefined
// (logs of non-positive numbers) or non-monotonic in distance are clamped, so
// that every cell of a real table yields a finite mean that falls with
// distance, as HorizontalDistanceM requires.
#pragma once

#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "shared/radio/cell.h"
#include "shared/radio/propagation.h"

namespace bimodal {

struct Cost231HataOptions {
  // Defaults for cells without their own values. 55 dBm (316 W) EIRP is a
  // typical macro sector: ~43 dBm at the connector plus ~15 dBi antenna gain,
  // less feeder loss. 900 MHz is GSM 900.
  double eirp_dbm = 55.0;
  double frequency_mhz = 900.0;  // in (0, 6000]
  // Metropolitan centre (dense tall buildings) rather than a medium-sized
  // city or suburb: +3 dB (COST-231 regime) or Hata's large-city a(hm).
  bool metropolitan = false;
  // Shadowing 1-sigma for cells without their own: 8 dB, within the 6-10 dB
  // usual for urban macro cells and at the top of the paper's measured
  // 2.2-8.3 dB (3.2).
  double shadowing_sigma_db = 8.0;
  // The link distance is clamped below at this: the formula was fitted at
  // 1-20 km, and its power grows without bound as d -> 0.
  double min_distance_m = 20.0;

  // Throws ConfigError naming the field.
  void Check() const;
};

// Okumura-Hata (Hata 1980, IEEE Trans. Veh. Technol. 29(3)) with the COST-231
// extension to 1500-2000 MHz (COST Action 231 final report, 1999, ch. 4). f in MHz,
// d in km, hb the antenna height and hm the receiver height in metres:
//   L = A + B log10 f - 13.82 log10 hb - a(hm) + (44.9 - 6.55 log10 hb) log10 d + Cm
// with the medium-city / suburban correction
//   a(hm) = (1.1 log10 f - 0.7) hm - (1.56 log10 f - 0.8),
// and, by frequency:
//   f >= 1500 MHz (COST-231): A = 46.3, B = 33.9, Cm = 3 dB if metropolitan
//     else 0; a(hm) as above in both cases (COST-231 keeps it).
//   f < 1500 MHz (Hata): A = 69.55, B = 26.16, Cm = 0; if metropolitan,
//     Hata's large-city correction a(hm) = 3.2 (log10(11.75 hm))^2 - 4.97
//     (his f >= 400 MHz form), or 8.29 (log10(1.54 hm))^2 - 1.1 below
//     400 MHz (his f <= 200 MHz form, which also covers his 200-400 MHz gap).
// Validity: f 150-2000 MHz, hb 30-200 m, hm 1-10 m, d 1-20 km. Outside it the
// formula is extrapolated (2000-6000 MHz with the COST-231 constants), except:
//   - d = max(d3D, min_distance_m). Hata's d is the ground distance; d3D is
//     used as in every model here; beyond 1 km and for hb <= 200 m the two
//     differ by < 2%, < 0.3 dB of loss.
//   - hb is clamped into [1, 1000] m inside the formula (d3D uses the true
//     height): below 1 m log10 hb turns negative (and -inf at 0); above,
//     the distance slope 44.9 - 6.55 log10 hb would keep shrinking (it
//     reaches 0 at 7200 km), so the bound keeps it >= 25.2 dB/decade.
//   - hm is clamped at >= 1 m inside a(hm) only: the large-city log turns
//     over below 0.085 m and diverges at 0.
//   - a cell's own frequency is clamped into [1, 6000] MHz (the floor keeps
//     the logs finite; a NaN counts as absent). The options' frequency is
//     checked to be in (0, 6000] instead, and used as is.
class Cost231HataModel final : public PropagationModel {
 public:
  static constexpr double kMinCellFrequencyMhz = 1.0;
  static constexpr double kMaxFrequencyMhz = 6000.0;

  // Throws ConfigError if `options` fail Check().
  explicit Cost231HataModel(const Cost231HataOptions& options = {});

  const Cost231HataOptions& options() const { return options_; }

  std::string_view name() const override { return "cost231-hata"; }
  double MeanRssDbm(const RadioCell& cell, const Eigen::Vector2d& position_in_enu,
                    double receiver_height_m) const override;
  double ShadowingSigmaDb(const RadioCell& cell) const override;
  // Closed form: the loss is affine in log10 d.
  double HorizontalDistanceM(const RadioCell& cell, double rss_dbm,
                             double receiver_height_m) const override;

  // The path loss L in dB at `horizontal_m` from the mast.
  double PathLossDb(const RadioCell& cell, double horizontal_m, double receiver_height_m) const;

  // EIRP and frequency in effect for `cell` (its own, clamped as above, else
  // the defaults).
  double EirpDbm(const RadioCell& cell) const;
  double FrequencyMhz(const RadioCell& cell) const;

 private:
  // L = at_1km_db + per_decade_db * log10(d / 1 km).
  struct LossLine {
    double at_1km_db;
    double per_decade_db;
  };
  LossLine Line(const RadioCell& cell, double receiver_height_m) const;

  Cost231HataOptions options_;
};

// The 3GPP TR 38.901 (V16/V17) scenarios implemented: urban macro and urban
// micro street canyon.
enum class Tr38901Scenario { kUma, kUmi };
enum class LineOfSight { kLos, kNlos };

struct Tr38901Options {
  Tr38901Scenario scenario = Tr38901Scenario::kUma;
  // The link condition is fixed per model: the mean of a mixed LOS/NLOS
  // channel is not a TR 38.901 quantity. A simulator that wants the mix
  // draws the condition per link with LosProbability() and uses two models.
  LineOfSight condition = LineOfSight::kNlos;
  // Defaults for cells without their own values (see Cost231HataOptions).
  double eirp_dbm = 55.0;
  double frequency_mhz = 900.0;  // in [500, 100000], the TR's 0.5-100 GHz
  // Shadowing 1-sigma for cells without their own; absent: the table's
  // sigma_SF (UMa 4 dB LOS / 6 dB NLOS, UMi 4 dB / 7.82 dB).
  std::optional<double> shadowing_sigma_db;

  // Throws ConfigError naming the field.
  void Check() const;
};

// 3GPP TR 38.901 path loss (Table 7.4.1-1), fc in GHz, distances in metres:
//   UMa LOS:  PL1 = 28.0 + 22 log10 d3D + 20 log10 fc
//             PL2 = 28.0 + 40 log10 d3D + 20 log10 fc - 9 log10(d'BP^2 + (hBS - hUT)^2)
//   UMa NLOS: max(PL_UMa-LOS, 13.54 + 39.08 log10 d3D + 20 log10 fc - 0.6 (hUT - 1.5))
//   UMi LOS:  PL1 = 32.4 + 21 log10 d3D + 20 log10 fc
//             PL2 = 32.4 + 40 log10 d3D + 20 log10 fc - 9.5 log10(d'BP^2 + (hBS - hUT)^2)
//   UMi NLOS: max(PL_UMi-LOS, 35.3 log10 d3D + 22.4 + 21.3 log10 fc - 0.3 (hUT - 1.5))
// PL1 holds for 10 m <= d2D <= d'BP, PL2 for d'BP <= d2D <= 5 km, with the
// breakpoint d'BP = 4 h'BS h'UT fc / c (fc in Hz, c = 3.0e8 m/s, note 1) and
// h' = h - hE. Choices where the TR leaves room or stops:
//   - LOS is computed as max(PL1, PL2). The two meet exactly at d2D = d'BP
//     (there d3D^2 = d'BP^2 + (hBS - hUT)^2, so PL2 - PL1 = 9 (UMi 9.5)
//     log10(d3D^2 / (d'BP^2 + (hBS - hUT)^2)) = 0), and PL2 > PL1 exactly
//     beyond it, so the max is the table's piecewise law, continuous, and
//     never decreasing with distance even where rounding would make the
//     branches disagree at the breakpoint.
//   - hE = 1 m. For UMa the TR draws hE = 1 m with probability
//     1/(1 + C(d2D, hUT)) and C = 0 for hUT < 13 m, so this is exact for
//     phones below 13 m; above, it is the most likely value, and the mean
//     stays deterministic.
//   - h'BS and h'UT are clamped at >= 0.01 m, so that d'BP > 0 for antennas
//     or phones at or below hE (a phone at 1 m): the breakpoint then falls
//     near the mast and PL2 holds, the limit of h'UT -> 0.
//   - Below d2D = 10 m the value at d2D = 10 m is used (constant); beyond
//     5 km the formulas are extrapolated.
//   - hBS and hUT are otherwise used as given (UMa assumes hBS = 25 m, UMi
//     10 m, 1.5 m <= hUT <= 22.5 m).
//   - A cell's own frequency is clamped into [500, 100000] MHz, the TR's
//     0.5-100 GHz (a NaN counts as absent); the options' is checked to be
//     in that range.
class Tr38901Model final : public PropagationModel {
 public:
  static constexpr double kMinFrequencyMhz = 500.0;
  static constexpr double kMaxFrequencyMhz = 100000.0;

  // Throws ConfigError if `options` fail Check().
  explicit Tr38901Model(const Tr38901Options& options = {});

  const Tr38901Options& options() const { return options_; }

  // "3gpp-38.901-uma-los", "-uma-nlos", "-umi-los" or "-umi-nlos".
  std::string_view name() const override;
  double MeanRssDbm(const RadioCell& cell, const Eigen::Vector2d& position_in_enu,
                    double receiver_height_m) const override;
  double ShadowingSigmaDb(const RadioCell& cell) const override;
  // By InvertMeanRss (propagation.h).
  double HorizontalDistanceM(const RadioCell& cell, double rss_dbm,
                             double receiver_height_m) const override;

  // The path loss PL in dB at `horizontal_m` from the mast.
  double PathLossDb(const RadioCell& cell, double horizontal_m, double receiver_height_m) const;

  // EIRP and frequency in effect for `cell` (its own, clamped as above, else
  // the defaults).
  double EirpDbm(const RadioCell& cell) const;
  double FrequencyMhz(const RadioCell& cell) const;

  // d'BP in metres for antenna and receiver heights above ground (hE = 1 m
  // and the 0.01 m clamp applied).
  static double BreakpointDistanceM(double antenna_height_m, double receiver_height_m,
                                    double frequency_mhz);

  // The LOS probability of Table 7.4.2-1 at `d2d_m`:
  //   UMa: 1 for d2D <= 18 m, else [18/d2D + exp(-d2D/63) (1 - 18/d2D)]
  //        (1 + C'(hUT) 5/4 (d2D/100)^3 exp(-d2D/150)),
  //        C'(hUT) = 0 for hUT <= 13 m, ((hUT - 13)/10)^1.5 for 13-23 m;
  //   UMi: 1 for d2D <= 18 m, else 18/d2D + exp(-d2D/36) (1 - 18/d2D).
  // hUT above 23 m is taken as 23 m (the table's end). The UMa product may
  // exceed 1 just past 18 m for tall receivers (1.006 at hUT = 23 m): it is
  // capped at 1.
  static double LosProbability(Tr38901Scenario scenario, double d2d_m, double receiver_height_m);

 private:
  // max(PL1, PL2) of the scenario's LOS law.
  double LosPathLossDb(double d3d_m, double antenna_height_m, double receiver_height_m,
                       double fc_ghz) const;

  Tr38901Options options_;
};

}  // namespace bimodal
