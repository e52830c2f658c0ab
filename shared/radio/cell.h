// A base-station cell as the propagation models see it: the cells table
// (shared/tables/cells.h) placed in the local ENU frame.
//
// Terrain is flat: the antenna is `height_m` above the ground and the phone
// some receiver height above the same ground, so a position is 2D (east,
// north) and heights enter only the link distance. The radio parameters are
// optional here on purpose: what a missing value means is the model's call
// (the log-distance model has defaults for P0 and n; COST-231 Hata, a later
// issue, derives its path loss from antenna heights and frequency instead).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/geodesy/geodesy.h"
#include "shared/tables/cells.h"

namespace bimodal {

struct RadioCell {
  std::string cell_id;
  Eigen::Vector2d position_in_enu = Eigen::Vector2d::Zero();  // of the mast, metres
  double height_m = 0.0;                                      // antenna above ground
  // Received power at the 1 m reference distance (the cells table's documented
  // assumption, not EIRP); absent: the model's default.
  std::optional<double> ref_power_dbm;
  std::optional<double> path_loss_exponent;  // > 0; absent: the model's default
  // 1-sigma of the log-normal shadowing on this cell's links. The cells table
  // has no such column; calibration files (a later issue) set it per cell.
  std::optional<double> shadowing_sigma_db;
  // For the models that derive power from a link budget (COST-231 Hata, 3GPP
  // TR 38.901): the cell's EIRP in dBm and its carrier frequency in MHz. The
  // cells table has neither; a radio model file sets them per cell. Absent:
  // the model's defaults.
  std::optional<double> eirp_dbm;
  std::optional<double> frequency_mhz;
  // Sector antenna: boresight clockwise from north in [0, 360), and its
  // half-power beamwidth in (0, 360]. Absent: omnidirectional.
  std::optional<double> azimuth_deg;
  std::optional<double> beamwidth_deg;
};

struct RadioCellsOptions {
  // Antenna height for rows without height_m: a typical urban macro mast
  // (3GPP TR 38.901 UMa uses 25 m).
  double default_height_m = 25.0;

  // Throws ConfigError naming the field.
  void Check() const;
};

// The cells of a table in `frame` (its positions projected onto the ENU
// plane; the table gives no altitude), index-aligned with `records`. Throws
// InputError(source, record line, "height_m") for a negative antenna height,
// the one value the table reader does not range-check.
std::vector<RadioCell> MakeRadioCells(const std::vector<CellRecord>& records, const EnuFrame& frame,
                                      const RadioCellsOptions& options,
                                      const std::string& source = "cells table");

}  // namespace bimodal
