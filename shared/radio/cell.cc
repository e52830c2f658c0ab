#include "shared/radio/cell.h"

#include <cmath>

#include "shared/util/error.h"
#include "shared/util/numbers.h"

namespace bimodal {

void RadioCellsOptions::Check() const {
  CheckOption(std::isfinite(default_height_m) && default_height_m >= 0.0,
              "RadioCellsOptions.default_height_m must be finite and >= 0");
}

std::vector<RadioCell> MakeRadioCells(const std::vector<CellRecord>& records, const EnuFrame& frame,
                                      const RadioCellsOptions& options, const std::string& source) {
  options.Check();
  std::vector<RadioCell> cells;
  cells.reserve(records.size());
  for (const CellRecord& record : records) {
    if (record.height_m && !(*record.height_m >= 0.0)) {
      throw InputError(
          source, record.line, "height_m",
          "antenna height " + FormatShortest(*record.height_m) + " m is below the ground");
    }
    RadioCell cell;
    cell.cell_id = record.cell_id;
    // The table has no altitude: the mast stands on the ground, and dropping
    // the ENU up component (the Earth's curvature, r^2 / 2R = 0.08 m at 1 km)
    // is the flat-terrain assumption of the models.
    Geodetic ground = record.position;
    ground.alt_m = 0.0;
    cell.position_in_enu = frame.ToEnu(ground).head<2>();
    cell.height_m = record.height_m.value_or(options.default_height_m);
    cell.ref_power_dbm = record.ref_power_dbm;
    cell.path_loss_exponent = record.path_loss_exponent;
    cell.azimuth_deg = record.azimuth_deg;
    cell.beamwidth_deg = record.beamwidth_deg;
    cells.push_back(std::move(cell));
  }
  return cells;
}

}  // namespace bimodal
