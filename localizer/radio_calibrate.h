// Radio calibration from drive-test reports with truth: log-distance models
// fitted to the links (report, cell) of the data.
//
// FitLogDistancePooled is the crude fit of issue 8: one model for all cells
// by ordinary least squares of the power against 10 log10(distance), blind
// to saturation, the sensitivity floor and per-cell differences: the
// baseline the robust fit is measured against.
//
// FitLogDistance (issue 9) is a maximum-likelihood (Tobit) fit:
//   - a heard power y is N(P0_c - n_c 10 log10 d, sigma) mixed with a small
//     uniform share of outliers (a wrong cell position, a reflection), so
//     that a few gross errors do not drag the fit;
//   - a power at the saturation value says only "at least that much"
//     (right-censored);
//   - a cell not heard in a report, though other reports of the data within
//     censor_radius_m of it hear the cell (so it is measurable there), was
//     below what the report could list (left-censored): below the weakest
//     power the report lists (plus a reporting step) when the report is
//     full (GSM lists the strongest six), else below the sensitivity floor; or, with a share
//     fitted with the rest, absent for reasons unrelated to its power (a
//     GSM phone measures only the neighbours its serving cell lists). A heard-only
//     fit sees just the links that happened to be strong, so its slope is
//     too shallow and its sigma too small;
//   - per cell, P0_c = P0 + dP_c and n_c = n + dn_c with Gaussian priors
//     on dP_c and dn_c (a hierarchical model): a cell heard a few times
//     stays near the pooled values, a well-sampled one gets its own.
// Solved by L-BFGS (Ceres' gradient solver) with analytic gradients.
// Shadowing correlation rho from the heard residuals of cell pairs in one
// report.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "localizer/radio_localize.h"
#include "localizer/radio_training.h"
#include "shared/radio/model_file.h"
#include "shared/tables/reports.h"
#include "shared/tables/truth.h"

namespace bimodal {

struct PooledFitStats {
  int64_t reports = 0;  // with a truth
  int64_t links = 0;    // (report, known cell) pairs fitted
  int64_t reports_without_truth = 0;
  int64_t unknown_cells = 0;  // measurements of cells absent from the table
};

// The model file of the fit: log-distance with the fitted P0, n and sigma,
// and rho from the residuals of cell pairs within reports (clamped to
// [0, 0.95]). Throws InputError when fewer than 10 links can be fitted or
// their distances do not spread (all at one range).
RadioModelSpec FitLogDistancePooled(const RadioSetup& setup, const std::vector<Report>& reports,
                                    const std::vector<TruthRecord>& truth,
                                    const std::string& reports_source,
                                    PooledFitStats* stats = nullptr);

struct CalibrationOptions {
  // Saturated and unheard links as censored observations (false: heard
  // links only, each taken at its value).
  bool censoring = true;
  // A P0 and n per cell about the pooled values (false: pooled only).
  bool per_cell = true;
  // 1-sigma of the per-cell priors: P0 within about 10 dB of the pooled
  // value (antenna gains, powers and losses differ by that), n within 1.
  double ref_power_prior_db = 10.0;
  double exponent_prior = 1.0;
  // Share of heard links that are outliers, spread uniformly over
  // outlier_range_db.
  double outlier_share = 0.02;
  double outlier_range_db = 80.0;
  // An unheard cell is censored where the data hears it within this
  // distance; elsewhere its absence says nothing about its power.
  double censor_radius_m = 100.0;
  // Start of the share of measurable cells absent regardless of their power
  // (fitted with the rest).
  double unheard_missing_share = 0.1;

  void Check() const;  // ConfigError naming the field
};

struct CalibrationFit {
  double ref_power_dbm = 0.0;  // pooled P0 at 1 m
  double path_loss_exponent = 0.0;
  double shadowing_sigma_db = 0.0;
  double shadowing_correlation = 0.0;
  double missing_share = 0.0;  // of measurable unheard cells, absent regardless
  int64_t heard_links = 0;
  int64_t saturated_links = 0;  // among the heard
  int64_t unheard_links = 0;    // censored at the report's limit
  int cells_fitted = 0;         // with a P0 and n of their own
  int iterations = 0;
  double seconds = 0.0;
};

// The model file of the fit (log-distance; per-cell P0 and n as cell
// overrides when per_cell). Throws InputError(reports_source) when fewer
// than 10 links can be fitted or their distances do not spread.
RadioModelSpec FitLogDistance(const RadioSetup& setup, const TrainingSet& training,
                              const CalibrationOptions& options, const std::string& reports_source,
                              CalibrationFit* fit = nullptr);

// log Phi(w) and phi(w) / Phi(w) (the inverse Mills ratio) of the standard
// normal, accurate far into the lower tail (asymptotic series below -8).
double LogNormalCdf(double w);
double InverseMillsRatio(double w);

}  // namespace bimodal
