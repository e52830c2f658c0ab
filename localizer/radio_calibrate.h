// A crude radio calibration from drive-test reports with truth: one
// log-distance model for all cells, fitted by ordinary least squares of the
// received power against 10 log10(distance) (pooled over every link), and
// the correlation of the residuals between cells of one report. It ignores
// saturation, the sensitivity floor and per-cell differences on purpose:
// it is the baseline the robust, per-cell calibration (issue 9) is measured
// against.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "localizer/radio_localize.h"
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

}  // namespace bimodal
