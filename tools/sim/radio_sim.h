// The simulator's radio side (issue 4): a cell layout around the scene, a
// spatially correlated shadowing field per cell, and measurement reports
// (NMR) as a GSM phone sends them, plus the CSV writers for both.
//
// Received power of cell i at position x (ENU metres, on the ground):
//   RSS_i(x) = mean_i(x) + S_i(x) [+ fading per report],
// mean_i from the PropagationModel (the localizer's very model), and the
// shadowing S_i(x) = sigma_i (sqrt(rho) C(x) + sqrt(1 - rho) U_i(x)) with C
// common to all cells and U_i each cell's own, all independent unit-variance
// Gaussian fields with exponential autocorrelation exp(-d / D) (Gudmundson
// 1991). So the shadowing of two cells at one place correlates with rho, the
// coefficient of the paper's eq. 6, and decays over D metres along a path.
// The fields are fixed at construction: one place always has one shadowing,
// so a shot and a track at that place report alike (fingerprinting relies on it).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/geodesy/geodesy.h"
#include "shared/radio/cell.h"
#include "shared/radio/propagation.h"
#include "shared/tables/cells.h"
#include "shared/tables/reports.h"
#include "shared/util/random.h"

namespace bimodal {

struct RadioSimOptions {
  // --- Cell layout: one omnidirectional cell per site.
  int num_cells = 12;
  // The scene's rectangle in ENU metres; sites are placed uniformly in it
  // grown by area_margin_m, at least min_site_spacing_m apart (urban GSM
  // inter-site distances are a few hundred metres).
  Eigen::Vector2d area_min_in_enu = Eigen::Vector2d(-250.0, -250.0);
  Eigen::Vector2d area_max_in_enu = Eigen::Vector2d(250.0, 250.0);
  double area_margin_m = 500.0;
  double min_site_spacing_m = 200.0;
  double antenna_height_min_m = 20.0;  // uniform in [min, max]
  double antenna_height_max_m = 40.0;
  // P0 (received power at 1 m) and n per cell, uniform in mean +- spread.
  double ref_power_mean_dbm = 15.0;
  double ref_power_spread_db = 3.0;
  double path_loss_exponent_mean = 3.5;
  double path_loss_exponent_spread = 0.2;

  // --- Shadowing. sigma is the paper's 2.2-8.3 dB, rho its 0.3-0.8 (3.2).
  // sigma applies to cells without their own RadioCell::shadowing_sigma_db.
  double shadowing_sigma_db = 6.0;
  // rho between cells at one place: 0.5 is the 3GPP system-simulation
  // convention between sites (TR 36.942, 4.5).
  double shadowing_correlation = 0.5;
  // D: 50 m is the urban macro NLOS value of 3GPP TR 38.901, table 7.5-6.
  double decorrelation_distance_m = 50.0;
  // The fields are sampled on a grid over the grown area plus a padding, and
  // interpolated bilinearly with a sub-grid residual that keeps the variance
  // (radio_sim.cc, StencilAt): the correlation is exp(-d / D) within 0.007
  // beyond two steps, smoother than that below one step. The padding keeps
  // the periodic grid from correlating opposite edges of the grown area
  // (exp(-2 * padding / D) = 0.007 for 2.5). Check refuses grids of more than
  // 2^22 nodes (64 MB per field).
  double grid_spacing_per_decorrelation = 0.2;  // step = this * D
  double grid_padding_decorrelations = 2.5;     // padding = this * D per side

  // --- Measurement, as a GSM NMR reports it.
  double fading_sigma_db = 0.0;  // fast fading and measurement noise, per report
  // Reported values are the levels sensitivity_dbm + k * quantization_step_db
  // up to the highest one at or below saturation_dbm (RxLev 0 to 63 with the
  // defaults); a step of 0 reports values unrounded, clipped at saturation.
  double quantization_step_db = 1.0;  // RxLev steps are 1 dB
  double sensitivity_dbm = -110.0;    // RxLev 0: weaker cells are not heard
  double saturation_dbm = -47.0;      // RxLev 63: stronger values are clipped here
  int max_cells_per_report = 7;       // serving cell + 6 neighbours
  double receiver_height_m = kDefaultReceiverHeightM;

  // Throws ConfigError naming the field.
  void Check() const;
};

// Generated cells: the table rows (ready for WriteCellsCsv) and the same
// cells in ENU, index-aligned, converted from the rows by MakeRadioCells so
// that the simulator and a localizer reading cells.csv see identical cells.
struct CellLayout {
  std::vector<CellRecord> records;
  std::vector<RadioCell> cells;
};

// Deterministic in `seed`. Values are rounded as a cells table would give
// them (lat/lon to 1e-9 degrees, ~0.1 mm; heights 0.1 m, kept within the
// options' bounds; P0 0.1 dB; n 0.01).
// Throws ConfigError when the sites do not fit the area at the spacing.
CellLayout MakeCellLayout(const RadioSimOptions& options, const EnuFrame& frame, uint64_t seed);

class RadioSimulator {
 public:
  // Draws the shadowing fields over the options' area; deterministic in
  // `seed`, each field from its own stream (a cell's field does not change
  // when cells are added). Throws ConfigError if `options` fail Check().
  RadioSimulator(std::vector<RadioCell> cells, std::shared_ptr<const PropagationModel> model,
                 const RadioSimOptions& options, uint64_t seed);
  ~RadioSimulator();
  RadioSimulator(RadioSimulator&&) noexcept;
  RadioSimulator& operator=(RadioSimulator&&) noexcept;

  const std::vector<RadioCell>& cells() const { return cells_; }
  const PropagationModel& model() const { return *model_; }
  const RadioSimOptions& options() const { return options_; }

  // S_i at `position_in_enu`, dB. The fields are periodic over the padded
  // grid, so any finite position has a value (NaN for a non-finite one);
  // within the grown area it is the process above.
  double ShadowingDb(size_t cell_index, const Eigen::Vector2d& position_in_enu) const;
  // Model mean + shadowing: before fading, floor, saturation and quantisation.
  double TrueRssDbm(size_t cell_index, const Eigen::Vector2d& position_in_enu) const;

  // The report a phone at `position_in_enu` sends: the max_cells_per_report
  // strongest cells at or above the sensitivity, strongest first (by the
  // power before quantisation, ties in cell order), after fading drawn from
  // `random` (one draw per cell, in cell order, when fading_sigma_db > 0),
  // quantised to the levels above and clipped at saturation. May hold fewer
  // than 3 cells, or none, far from the cells.
  Report MakeReport(const std::string& report_id, const Eigen::Vector2d& position_in_enu,
                    Random& random) const;

 private:
  struct Fields;

  std::vector<RadioCell> cells_;
  std::shared_ptr<const PropagationModel> model_;
  RadioSimOptions options_;
  std::unique_ptr<Fields> fields_;
};

// cells.csv as FORMATS.md gives it: cell_id,lat,lon,height_m,ref_power_dbm,
// path_loss_exponent (empty where a record lacks the value), plus
// azimuth_deg,beamwidth_deg when any record has them. Atomic; throws IoError.
void WriteCellsCsv(const std::string& path, const std::vector<CellRecord>& cells);

// reports.csv in long format, one row per cell heard: report_id,cell_id,
// rss_dbm, plus track_id, time_s and timing_advance when any report has them.
// A report without cells has no row, so it is absent when read back. Atomic;
// throws IoError.
void WriteReportsCsv(const std::string& path, const std::vector<Report>& reports);

}  // namespace bimodal
