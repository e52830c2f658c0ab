// Grouped k-fold cross-validation of the radio estimators on drive-test
// data (issue 9): tracks never split between training and test. Per fold,
// on the training tracks only: the censored per-cell calibration (and, for
// the report, the heard-only one), the fingerprint with its tempering; then
// every estimator places the fold's test reports (and, with `track`, the
// fusion filter tracks each test track through all its reports). The results are the
// localizer's JSON Lines (with "fold"), pooled over folds, for `evaluate`.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "localizer/fingerprint_estimators.h"
#include "localizer/locate.h"
#include "localizer/radio_calibrate.h"
#include "shared/tables/cells.h"
#include "shared/tables/reports.h"
#include "shared/tables/truth.h"

namespace bimodal {

struct CrossValidationOptions {
  int folds = 5;       // by TrackFold: track_id mod folds
  int only_fold = -1;  // >= 0: run that fold alone
  int test_every = 1;  // place every n-th test report of a fold (1: all)
  int threads = 2;
  std::vector<RadioMethod> methods = {
      RadioMethod::kFingerprint, RadioMethod::kMaximumLikelihood, RadioMethod::kLeastSquares,
      RadioMethod::kCircles,     RadioMethod::kNearestNeighbours, RadioMethod::kStrongestCell,
      RadioMethod::kCentroid};
  CalibrationOptions calibration;
  FingerprintTrainingOptions fingerprint;
  // Also track each test track's reports (all of them, in time order) with
  // the fusion filter on the fold's fingerprint: estimate "track" (issue 10).
  bool track = false;
  LocateOptions locate;

  void Check() const;  // ConfigError naming the field
};

struct FoldReport {
  int fold = 0;
  int training_reports = 0;
  int training_tracks = 0;
  int test_reports = 0;              // placed by every method
  CalibrationFit heard_only;         // pooled, heard links only
  CalibrationFit censored;           // per cell, censored (the model the estimators use)
  double fingerprint_seconds = 0.0;  // training with its tempering
  size_t fingerprint_bytes = 0;
  size_t fingerprint_nodes = 0;
  size_t fingerprint_entries = 0;
  double temperature = 1.0;
  double neighbour_radius_m = 0.0;
  // Mean time per test report, by method (in `methods` order).
  std::vector<double> seconds_per_report;
  // Over every report of the test tracks (with smoothing: both filters and the smoother).
  double track_seconds_per_report = 0.0;
};

struct CrossValidationResult {
  std::string results_jsonl;  // one line per test report, folds pooled
  std::vector<FoldReport> folds;
};

// Throws InputError when no fold has both training and test reports.
CrossValidationResult CrossValidateRadio(const std::vector<CellRecord>& cells,
                                         const std::string& cells_source,
                                         const std::vector<Report>& reports,
                                         const std::vector<TruthRecord>& truth,
                                         const std::string& reports_source,
                                         const CrossValidationOptions& options);

nlohmann::ordered_json FoldReportJson(const FoldReport& fold,
                                      const std::vector<RadioMethod>& methods);

}  // namespace bimodal
