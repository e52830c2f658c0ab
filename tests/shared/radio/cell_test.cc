#include "shared/radio/cell.h"

#include <cmath>

#include <gtest/gtest.h>

#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"

namespace bimodal {
namespace {

const Geodetic kOrigin{43.4723, -80.5449, 0.0};

CellRecord RecordAt(const EnuFrame& frame, const std::string& id, double east_m, double north_m) {
  CellRecord record;
  record.cell_id = id;
  record.position = frame.ToGeodetic(Eigen::Vector3d(east_m, north_m, 0.0));
  record.position.alt_m = 0.0;  // as the table reader gives it
  return record;
}

TEST(MakeRadioCells, PlacesCellsInEnuAndKeepsTheirParameters) {
  const EnuFrame frame(kOrigin);
  CellRecord full = RecordAt(frame, "6188-26050", 300.0, -400.0);
  full.height_m = 32.5;
  full.ref_power_dbm = 12.0;
  full.path_loss_exponent = 3.1;
  full.azimuth_deg = 120.0;
  full.beamwidth_deg = 65.0;
  const std::vector<RadioCell> cells =
      MakeRadioCells({full, RecordAt(frame, "bare", 0.0, 0.0)}, frame, RadioCellsOptions());
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0].cell_id, "6188-26050");
  // Dropping the ENU up component (curvature, 0.02 m at 500 m) moves the
  // point by 0.02 m * 500 m / R = 2e-6 m horizontally.
  EXPECT_NEAR(cells[0].position_in_enu.x(), 300.0, 1e-5);
  EXPECT_NEAR(cells[0].position_in_enu.y(), -400.0, 1e-5);
  EXPECT_EQ(cells[0].height_m, 32.5);
  EXPECT_EQ(cells[0].ref_power_dbm, 12.0);
  EXPECT_EQ(cells[0].path_loss_exponent, 3.1);
  EXPECT_EQ(cells[0].azimuth_deg, 120.0);
  EXPECT_EQ(cells[0].beamwidth_deg, 65.0);
  EXPECT_FALSE(cells[0].shadowing_sigma_db.has_value());
  EXPECT_NEAR(cells[1].position_in_enu.norm(), 0.0, 1e-9);
}

TEST(MakeRadioCells, MissingHeightTakesTheDefaultAndRadioParametersStayAbsent) {
  const EnuFrame frame(kOrigin);
  RadioCellsOptions options;
  options.default_height_m = 18.0;
  const std::vector<RadioCell> cells =
      MakeRadioCells({RecordAt(frame, "a", 10.0, 20.0)}, frame, options);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0].height_m, 18.0);
  // What a missing P0 or n means is the model's call (propagation.h).
  EXPECT_FALSE(cells[0].ref_power_dbm.has_value());
  EXPECT_FALSE(cells[0].path_loss_exponent.has_value());
  EXPECT_FALSE(cells[0].azimuth_deg.has_value());
}

TEST(MakeRadioCells, RefusesAnAntennaBelowTheGround) {
  const EnuFrame frame(kOrigin);
  CellRecord record = RecordAt(frame, "low", 0.0, 0.0);
  record.height_m = -3.0;
  record.line = 7;
  EXPECT_INPUT_ERROR(MakeRadioCells({record}, frame, RadioCellsOptions(), "cells.csv"), "cells.csv",
                     7, "height_m", "below the ground");
  // NaN, which only a caller (not the table reader) can produce, likewise.
  record.height_m = std::nan("");
  EXPECT_INPUT_ERROR(MakeRadioCells({record}, frame, RadioCellsOptions(), "cells.csv"), "cells.csv",
                     7, "height_m", "below the ground");
  // A mast at ground level is fine.
  record.height_m = 0.0;
  EXPECT_EQ(MakeRadioCells({record}, frame, RadioCellsOptions()).at(0).height_m, 0.0);
}

TEST(RadioCellsOptions, CheckNamesTheField) {
  EXPECT_NO_THROW(RadioCellsOptions().Check());
  testing::ExpectCheckFails<RadioCellsOptions>(
      [](RadioCellsOptions& o) { o.default_height_m = -1.0; }, "default_height_m");
  testing::ExpectCheckFails<RadioCellsOptions>(
      [](RadioCellsOptions& o) { o.default_height_m = std::nan(""); }, "default_height_m");
  const EnuFrame frame(kOrigin);
  RadioCellsOptions bad;
  bad.default_height_m = -1.0;
  EXPECT_THROW(MakeRadioCells({}, frame, bad), ConfigError);
}

}  // namespace
}  // namespace bimodal
