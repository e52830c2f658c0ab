// Drive-test data as the radio calibration and the fingerprint learn from
// it (issue 9): reports joined with their truth, positions in the setup's
// ENU frame, and what the data says about its own measurement process (the
// most cells one report lists, the power strong signals are clipped to, the
// weakest power heard). Also the grouped folds of cross-validation.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "localizer/radio_localize.h"
#include "shared/tables/reports.h"
#include "shared/tables/truth.h"

namespace bimodal {

struct TrainingReport {
  std::string report_id;
  std::string track_id;                                       // empty when the report has none
  Eigen::Vector2d position_in_enu = Eigen::Vector2d::Zero();  // the truth
  // (index into RadioSetup::cells(), rss_dbm), strongest first.
  std::vector<std::pair<int, double>> heard;
  int listed = 0;  // cells the report lists, known or not
};

struct TrainingSet {
  std::vector<TrainingReport> reports;  // with a truth and at least one known cell
  // The most cells any report lists: a report that lists this many may have
  // left out cells stronger than the sensitivity floor (GSM NMRs keep the
  // strongest six), one with fewer heard everything above the floor.
  int max_reported = 0;
  // The power strong signals are clipped to, when the data piles up there
  // (the highest value is more frequent than the one below it, and at
  // least 20 links have it): GSM RxLev ends at -48 dBm, many phones at -51.
  std::optional<double> saturation_dbm;
  // The sensitivity floor: the 0.1% quantile of the heard powers.
  double floor_dbm = -110.0;
  // The reporting step (GSM RxLev: 1 dB, 2 dB in some logs): the smallest
  // gap between distinct heard powers when at least a tenth of the gaps
  // are that small and it is at least 0.5 dB, else 0 (unquantised). A
  // cell left out of a full report may lie up to a step above the weakest
  // level listed.
  double level_step_db = 0.0;
  int64_t links = 0;
  int64_t reports_without_truth = 0;
  int64_t reports_without_known_cell = 0;
  int64_t unknown_cells = 0;  // measurements of cells absent from the table
};

// Joins `reports` with `truth` by report_id. Throws InputError(reports_source)
// when no report has both a truth and a known cell.
TrainingSet MakeTrainingSet(const RadioSetup& setup, const std::vector<Report>& reports,
                            const std::vector<TruthRecord>& truth,
                            const std::string& reports_source);

// The cross-validation fold of a track: its id mod `folds` when the id is a
// non-negative integer (folds by track_id mod 5, as the issue asks), else a
// stable hash of the text mod `folds`. Reports without a track are fold 0.
int TrackFold(const std::string& track_id, int folds);

// Per report of `set`, the cells (by index, ascending) that reports of the
// set within `radius_m` of it hear: where a cell is measurable.
std::vector<std::vector<int>> CellsHeardNear(const TrainingSet& set, int num_cells,
                                             double radius_m);

// The reports of `set` whose track is (`keep` true) or is not in `fold`,
// with the set's measurement-process fields copied.
TrainingSet SelectFold(const TrainingSet& set, int fold, int folds, bool keep);

}  // namespace bimodal
