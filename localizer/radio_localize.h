// The radio path of the localizer as a library: the cells in a local ENU
// frame with the radio model applied, every report placed by the chosen
// estimators, and the results as JSON (FORMATS.md, "Localization result").
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "localizer/radio_estimators.h"
#include "localizer/radio_problem.h"
#include "shared/geodesy/geodesy.h"
#include "shared/radio/model_file.h"
#include "shared/tables/cells.h"
#include "shared/tables/reports.h"

namespace bimodal {

// The cells and the model, fixed for a run.
class RadioSetup {
 public:
  // The ENU frame is centred on `origin`, by default on the mean of the
  // cells' positions (a fingerprint keeps the frame it was trained in). `spec`
  // per-cell values override the table; ids of `spec` without a cell are
  // logged as a warning. Throws InputError (from MakeRadioCells) and
  // ConfigError (from the model's options); needs at least one cell.
  RadioSetup(const std::vector<CellRecord>& records, const RadioModelSpec& spec,
             const std::string& cells_source, const std::optional<Geodetic>& origin = {});

  const EnuFrame& frame() const { return frame_; }
  const std::vector<RadioCell>& cells() const { return cells_; }
  const RadioModelSpec& spec() const { return spec_; }
  const RadioContext& context() const { return context_; }
  RadioObservation Observe(const Report& report) const;

 private:
  EnuFrame frame_;
  std::vector<RadioCell> cells_;
  RadioModelSpec spec_;
  std::shared_ptr<const PropagationModel> model_;
  RadioContext context_;
  std::unique_ptr<CellIndex> index_;
};

// A 2x2 matrix as [[a, b], [c, d]].
nlohmann::ordered_json Matrix2Json(const Eigen::Matrix2d& matrix);
// {"lat", "lng"} of a position in `frame`.
nlohmann::ordered_json LocationJson(const EnuFrame& frame, const Eigen::Vector2d& position_in_enu);
// {"cells_heard", "cells_known", "unknown_cells"} of a report.
nlohmann::ordered_json RadioObservationJson(const RadioObservation& observation);

// One fix: method, status, reason, location (lat, lng), accuracy (radius, m),
// covariance_enu (m^2, east-north), cells_used, iterations [, circles].
// No location and accuracy when the fix failed.
nlohmann::ordered_json RadioFixJson(const RadioFix& fix, const EnuFrame& frame);

// One report's result: report_id (track_id, time_s echoed), the first fix's
// fields at the top level, "radio" with the cells heard, used and unknown,
// and "estimates" with every fix (the first included), for evaluation.
nlohmann::ordered_json RadioResultJson(const Report& report, const RadioObservation& observation,
                                       const std::vector<RadioFix>& fixes, const EnuFrame& frame);

}  // namespace bimodal
