#include "tools/sim/radio_sim.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <utility>

#include <unsupported/Eigen/FFT>

#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

bool IsFinite(double value) { return std::isfinite(value); }

// Rounds to a multiple of 1 / scale, e.g. scale 10 for 0.1 steps. Dividing the
// rounded integer gives the double nearest to the decimal, which
// FormatShortest then writes with no more digits than the step has.
double RoundToScale(double value, double scale) { return std::round(value * scale) / scale; }

// Decorrelated seeds for the fields' streams from one seed (SplitMix64 of
// the stream's point on the Weyl sequence).
uint64_t FieldSeed(uint64_t seed, uint64_t stream) {
  return SplitMix64(seed + 0x9e3779b97f4a7c15ULL * stream);
}

// The smallest n' >= n whose prime factors are 2, 3 and 5, sizes for which
// kissfft (behind Eigen's FFT) is fast.
int NextFftSize(int n) {
  for (int candidate = std::max(n, 1);; ++candidate) {
    int rest = candidate;
    for (const int factor : {2, 3, 5}) {
      while (rest % factor == 0) rest /= factor;
    }
    if (rest == 1) return candidate;
  }
}

using Complex = std::complex<double>;

// In-place 2D DFT (unnormalised, e^{-i...}) of a row-major nx x ny array.
void Fft2d(std::vector<Complex>& data, int nx, int ny) {
  Eigen::FFT<double> fft;
  std::vector<Complex> in(std::max(nx, ny));
  std::vector<Complex> out(in.size());
  for (int row = 0; row < ny; ++row) {
    std::copy_n(data.begin() + static_cast<ptrdiff_t>(row) * nx, nx, in.begin());
    fft.fwd(out.data(), in.data(), nx);
    std::copy_n(out.begin(), nx, data.begin() + static_cast<ptrdiff_t>(row) * nx);
  }
  for (int column = 0; column < nx; ++column) {
    for (int row = 0; row < ny; ++row) in[row] = data[static_cast<size_t>(row) * nx + column];
    fft.fwd(out.data(), in.data(), ny);
    for (int row = 0; row < ny; ++row) data[static_cast<size_t>(row) * nx + column] = out[row];
  }
}

// The periodic grid the shadowing fields live on.
struct FieldGrid {
  Eigen::Vector2d origin_in_enu = Eigen::Vector2d::Zero();  // node (0, 0)
  double spacing_m = 1.0;
  int nx = 1;
  int ny = 1;
  size_t size() const { return static_cast<size_t>(nx) * ny; }
};

// Refused by Check: every field keeps 16 bytes per node (and the FFT as many
// again while drawing it), so 2^22 nodes (2048 x 2048, e.g. 20 km square at the
// default 10 m step) are 64 MB per field, one field per cell plus one.
constexpr double kMaxGridNodes = 4194304.0;

// The grid covers the area grown by the margin and a padding, so that the
// torus wraps no two points of the grown area closer than 2 * padding.
// Returns the lowest corner and the number of steps per axis, in double so
// that Check can refuse a huge grid before any integer conversion.
struct GridExtent {
  Eigen::Vector2d low_in_enu;
  double spacing_m = 1.0;
  Eigen::Vector2d steps;
};

GridExtent MakeGridExtent(const RadioSimOptions& options) {
  const double decorrelation_m = options.decorrelation_distance_m;
  const double padding_m =
      options.area_margin_m + options.grid_padding_decorrelations * decorrelation_m;
  GridExtent extent;
  extent.low_in_enu = options.area_min_in_enu.array() - padding_m;
  extent.spacing_m = options.grid_spacing_per_decorrelation * decorrelation_m;
  const Eigen::Vector2d size_m =
      (options.area_max_in_enu - options.area_min_in_enu).array() + 2 * padding_m;
  extent.steps = (size_m / extent.spacing_m).array().ceil();
  return extent;
}

FieldGrid MakeFieldGrid(const RadioSimOptions& options) {
  const GridExtent extent = MakeGridExtent(options);
  FieldGrid grid;
  grid.origin_in_enu = extent.low_in_enu;
  grid.spacing_m = extent.spacing_m;
  grid.nx = NextFftSize(static_cast<int>(extent.steps.x()));
  grid.ny = NextFftSize(static_cast<int>(extent.steps.y()));
  return grid;
}

// Circulant embedding (Dietrich and Newsam 1997; Wood and Chan 1994): the
// covariance exp(-d / D) wrapped onto the torus of the grid is a block-
// circulant matrix, diagonalised by the 2D DFT; its eigenvalues are the DFT
// of its first row. Returns sqrt(lambda_k / sum(lambda)), with the few slightly
// negative eigenvalues of a wrapped exponential set to 0, so that the field
// below has unit variance exactly.
std::vector<double> SpectralAmplitudes(const FieldGrid& grid, double decorrelation_m) {
  std::vector<Complex> covariance(grid.size());
  for (int row = 0; row < grid.ny; ++row) {
    const int dy = std::min(row, grid.ny - row);
    for (int column = 0; column < grid.nx; ++column) {
      const int dx = std::min(column, grid.nx - column);
      const double distance_m = grid.spacing_m * std::hypot(dx, dy);
      covariance[static_cast<size_t>(row) * grid.nx + column] =
          std::exp(-distance_m / decorrelation_m);
    }
  }
  Fft2d(covariance, grid.nx, grid.ny);
  std::vector<double> amplitudes(grid.size());
  double total = 0.0;
  for (size_t k = 0; k < amplitudes.size(); ++k) {
    amplitudes[k] = std::max(covariance[k].real(), 0.0);
    total += amplitudes[k];
  }
  for (double& amplitude : amplitudes) amplitude = std::sqrt(amplitude / total);
  return amplitudes;
}

// One unit-variance field on the grid's nodes: Re(DFT(a_k Z_k)) with Z_k
// complex standard normal (real and imaginary parts N(0, 1)) has covariance
// sum_k a_k^2 cos(...), the wrapped exponential. The imaginary part is an
// independent second field, left unused so that every field has its own seed.
// Then one N(0, 1) per node, independent of all else, for the sub-grid
// residual (see StencilAt), drawn from the same stream after the spectrum.
struct NodeField {
  std::vector<double> smooth;    // the exponential field at the nodes
  std::vector<double> residual;  // white noise at the nodes
};

NodeField SampleField(const FieldGrid& grid, const std::vector<double>& amplitudes, uint64_t seed) {
  Random random(seed);
  std::vector<Complex> spectrum(grid.size());
  for (size_t k = 0; k < spectrum.size(); ++k) {
    const double re = random.Normal(0.0, 1.0);
    const double im = random.Normal(0.0, 1.0);
    spectrum[k] = amplitudes[k] * Complex(re, im);
  }
  Fft2d(spectrum, grid.nx, grid.ny);
  NodeField field;
  field.smooth.resize(grid.size());
  for (size_t k = 0; k < field.smooth.size(); ++k) field.smooth[k] = spectrum[k].real();
  field.residual.resize(grid.size());
  for (double& value : field.residual) value = random.Normal(0.0, 1.0);
  return field;
}

// The four grid nodes around a position, their bilinear weights w, and the
// weights of the sub-grid residual. Bilinear interpolation alone has variance
// v = w' C w < 1 between nodes (0.85 at a cell centre with step D / 5): the
// exponential's short-range roughness is lost. Scaling w by 1 / sqrt(v) would
// restore sigma but inflate the correlation at every longer lag by the same
// factor (+0.07 at D / 2, +0.045 at D with step D / 5). Instead the missing
// variance 1 - v is added as an independent residual: the bilinear
// interpolation of the nodes' white noise, scaled to variance 1 - v. It is 0 at
// the nodes, continuous, and uncorrelated between points that share no node,
// so the field has unit variance everywhere and, beyond such lags, the
// covariance of the interpolated exponential field, w_p' C w_q. Averaged over
// positions and directions that is within 0.007 of exp(-d / D) beyond two
// steps (0.004 at D / 2, 0.0005 at D and 2 D) for step D / 5, and closer for
// finer grids. Below a grid step the field is smoother than the exponential
// (correlation 0.94 instead of 0.90 at D / 10 for step D / 5).
struct Stencil {
  size_t nodes[4] = {0, 0, 0, 0};
  double weights[4] = {0.0, 0.0, 0.0, 0.0};
  double residual_weights[4] = {0.0, 0.0, 0.0, 0.0};
};

// Index of `index` on a periodic axis of n nodes; fmod keeps it exact for any
// finite double, where a cast to an integer could overflow.
size_t WrapIndex(double index, int n) {
  double wrapped = std::fmod(index, static_cast<double>(n));
  if (wrapped < 0.0) wrapped += n;
  return std::min(static_cast<size_t>(wrapped), static_cast<size_t>(n - 1));
}

// `position_in_enu` must be finite.
Stencil StencilAt(const FieldGrid& grid, const Eigen::Vector2d& position_in_enu,
                  double decorrelation_m) {
  const Eigen::Vector2d g = (position_in_enu - grid.origin_in_enu) / grid.spacing_m;
  const double x0 = std::floor(g.x());
  const double y0 = std::floor(g.y());
  const double fx = g.x() - x0;
  const double fy = g.y() - y0;
  // Periodic wrap: the fields are defined on the torus, so everywhere.
  const size_t ix0 = WrapIndex(x0, grid.nx);
  const size_t ix1 = (ix0 + 1) % grid.nx;
  const size_t iy0 = WrapIndex(y0, grid.ny);
  const size_t iy1 = (iy0 + 1) % grid.ny;
  Stencil stencil;
  stencil.nodes[0] = iy0 * grid.nx + ix0;
  stencil.nodes[1] = iy0 * grid.nx + ix1;
  stencil.nodes[2] = iy1 * grid.nx + ix0;
  stencil.nodes[3] = iy1 * grid.nx + ix1;
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  const double side = std::exp(-grid.spacing_m / decorrelation_m);
  const double diagonal = std::exp(-std::sqrt(2.0) * grid.spacing_m / decorrelation_m);
  const double squares = w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3];
  const double variance = squares +
                          2 * side * (w[0] * w[1] + w[2] * w[3] + w[0] * w[2] + w[1] * w[3]) +
                          2 * diagonal * (w[0] * w[3] + w[1] * w[2]);
  const double residual_scale = std::sqrt(std::max(1.0 - variance, 0.0) / squares);
  for (int k = 0; k < 4; ++k) {
    stencil.weights[k] = w[k];
    stencil.residual_weights[k] = w[k] * residual_scale;
  }
  return stencil;
}

double Interpolate(const NodeField& field, const Stencil& stencil) {
  double value = 0.0;
  for (int k = 0; k < 4; ++k) {
    value += stencil.weights[k] * field.smooth[stencil.nodes[k]] +
             stencil.residual_weights[k] * field.residual[stencil.nodes[k]];
  }
  return value;
}

// Dart throwing (a Poisson-disc layout): uniform sites, each at least
// `spacing_m` from all before it.
std::vector<Eigen::Vector2d> PlaceSites(const RadioSimOptions& options, Random& random) {
  const Eigen::Vector2d low = options.area_min_in_enu.array() - options.area_margin_m;
  const Eigen::Vector2d high = options.area_max_in_enu.array() + options.area_margin_m;
  std::vector<Eigen::Vector2d> sites;
  const int64_t max_attempts = 1000 * static_cast<int64_t>(options.num_cells);
  for (int64_t attempt = 0;
       attempt < max_attempts && sites.size() < static_cast<size_t>(options.num_cells); ++attempt) {
    const Eigen::Vector2d site(random.Uniform(low.x(), high.x()),
                               random.Uniform(low.y(), high.y()));
    const bool far_enough = std::all_of(sites.begin(), sites.end(), [&](const auto& other) {
      return (other - site).norm() >= options.min_site_spacing_m;
    });
    if (far_enough) sites.push_back(site);
  }
  CheckOption(sites.size() == static_cast<size_t>(options.num_cells),
              "radio.min_site_spacing_m: " + std::to_string(options.num_cells) +
                  " sites do not fit " + FormatShortest(options.min_site_spacing_m) +
                  " m apart in the area grown by area_margin_m");
  return sites;
}

// A CSV field as the project's reader (shared/tables/csv.h) reads it back.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

void AppendOptional(std::string* out, const std::optional<double>& value) {
  *out += ',';
  if (value) AppendShortest(out, *value);
}

}  // namespace

void RadioSimOptions::Check() const {
  CheckOption(num_cells >= 1, "radio.num_cells must be >= 1");
  CheckOption(area_min_in_enu.allFinite() && area_max_in_enu.allFinite() &&
                  (area_max_in_enu.array() > area_min_in_enu.array()).all(),
              "radio.area_max_in_enu must exceed area_min_in_enu (finite)");
  CheckOption(IsFinite(area_margin_m) && area_margin_m >= 0.0,
              "radio.area_margin_m must be finite and >= 0");
  CheckOption(IsFinite(min_site_spacing_m) && min_site_spacing_m >= 0.0,
              "radio.min_site_spacing_m must be finite and >= 0");
  CheckOption(IsFinite(antenna_height_max_m) && antenna_height_min_m >= 0.0 &&
                  antenna_height_min_m <= antenna_height_max_m,
              "radio.antenna_height_min_m must be in [0, antenna_height_max_m]");
  CheckOption(IsFinite(ref_power_mean_dbm), "radio.ref_power_mean_dbm must be finite");
  CheckOption(IsFinite(ref_power_spread_db) && ref_power_spread_db >= 0.0,
              "radio.ref_power_spread_db must be finite and >= 0");
  CheckOption(IsFinite(path_loss_exponent_mean) && path_loss_exponent_spread >= 0.0 &&
                  path_loss_exponent_mean - path_loss_exponent_spread > 0.0,
              "radio.path_loss_exponent_mean - path_loss_exponent_spread must be > 0");
  CheckOption(IsFinite(shadowing_sigma_db) && shadowing_sigma_db >= 0.0,
              "radio.shadowing_sigma_db must be finite and >= 0");
  CheckOption(shadowing_correlation >= 0.0 && shadowing_correlation <= 1.0,
              "radio.shadowing_correlation must be in [0, 1]");
  CheckOption(IsFinite(decorrelation_distance_m) && decorrelation_distance_m > 0.0,
              "radio.decorrelation_distance_m must be finite and > 0");
  // Coarser grids lose the exponential's short-range decay to interpolation.
  CheckOption(grid_spacing_per_decorrelation > 0.0 && grid_spacing_per_decorrelation <= 0.5,
              "radio.grid_spacing_per_decorrelation must be in (0, 0.5]");
  CheckOption(IsFinite(grid_padding_decorrelations) && grid_padding_decorrelations >= 0.0,
              "radio.grid_padding_decorrelations must be finite and >= 0");
  const Eigen::Vector2d steps = MakeGridExtent(*this).steps;
  CheckOption(steps.prod() <= kMaxGridNodes,
              "radio.grid_spacing_per_decorrelation: the shadowing grid over the area "
              "would have " +
                  FormatShortest(steps.prod()) + " nodes, more than " +
                  FormatShortest(kMaxGridNodes) +
                  " (raise it or decorrelation_distance_m, or shrink the area or margin)");
  CheckOption(IsFinite(fading_sigma_db) && fading_sigma_db >= 0.0,
              "radio.fading_sigma_db must be finite and >= 0");
  CheckOption(IsFinite(quantization_step_db) && quantization_step_db >= 0.0,
              "radio.quantization_step_db must be finite and >= 0");
  // Reports must stay readable: the reader refuses values outside kRssRangeDbm.
  CheckOption(
      kRssRangeDbm.Contains(sensitivity_dbm) && kRssRangeDbm.Contains(saturation_dbm) &&
          sensitivity_dbm < saturation_dbm,
      "radio.sensitivity_dbm must be below saturation_dbm, both in " + kRssRangeDbm.ToString());
  CheckOption(max_cells_per_report >= 1, "radio.max_cells_per_report must be >= 1");
  CheckOption(IsFinite(receiver_height_m) && receiver_height_m >= 0.0,
              "radio.receiver_height_m must be finite and >= 0");
}

CellLayout MakeCellLayout(const RadioSimOptions& options, const EnuFrame& frame, uint64_t seed) {
  options.Check();
  Random random(seed);
  const std::vector<Eigen::Vector2d> sites = PlaceSites(options, random);
  CellLayout layout;
  for (size_t i = 0; i < sites.size(); ++i) {
    char id[32];
    std::snprintf(id, sizeof(id), "sim-%03zu", i + 1);
    CellRecord record;
    record.cell_id = id;
    const Geodetic geodetic = frame.ToGeodetic(Eigen::Vector3d(sites[i].x(), sites[i].y(), 0.0));
    record.position.lat_deg = RoundToScale(geodetic.lat_deg, 1e9);
    record.position.lon_deg = RoundToScale(geodetic.lon_deg, 1e9);
    // Rounding must not leave [min, max] when the bounds are finer than 0.1 m.
    record.height_m = std::clamp(
        RoundToScale(random.Uniform(options.antenna_height_min_m, options.antenna_height_max_m),
                     10.0),
        options.antenna_height_min_m, options.antenna_height_max_m);
    record.ref_power_dbm = RoundToScale(
        options.ref_power_mean_dbm + random.Uniform(-1.0, 1.0) * options.ref_power_spread_db, 10.0);
    // The table requires n > 0, which rounding to 0.01 must not undo.
    record.path_loss_exponent = std::max(
        0.01, RoundToScale(options.path_loss_exponent_mean +
                               random.Uniform(-1.0, 1.0) * options.path_loss_exponent_spread,
                           100.0));
    layout.records.push_back(std::move(record));
  }
  layout.cells = MakeRadioCells(layout.records, frame, RadioCellsOptions());
  return layout;
}

struct RadioSimulator::Fields {
  FieldGrid grid;
  double decorrelation_m = 1.0;
  NodeField common;            // C
  std::vector<NodeField> own;  // U_i
};

RadioSimulator::RadioSimulator(std::vector<RadioCell> cells,
                               std::shared_ptr<const PropagationModel> model,
                               const RadioSimOptions& options, uint64_t seed)
    : cells_(std::move(cells)), model_(std::move(model)), options_(options) {
  options_.Check();
  CheckOption(model_ != nullptr, "RadioSimulator needs a propagation model");
  fields_ = std::make_unique<Fields>();
  fields_->grid = MakeFieldGrid(options_);
  fields_->decorrelation_m = options_.decorrelation_distance_m;
  const std::vector<double> amplitudes =
      SpectralAmplitudes(fields_->grid, fields_->decorrelation_m);
  fields_->common = SampleField(fields_->grid, amplitudes, FieldSeed(seed, 0));
  for (size_t i = 0; i < cells_.size(); ++i) {
    fields_->own.push_back(SampleField(fields_->grid, amplitudes, FieldSeed(seed, i + 1)));
  }
}

RadioSimulator::~RadioSimulator() = default;
RadioSimulator::RadioSimulator(RadioSimulator&&) noexcept = default;
RadioSimulator& RadioSimulator::operator=(RadioSimulator&&) noexcept = default;

double RadioSimulator::ShadowingDb(size_t cell_index,
                                   const Eigen::Vector2d& position_in_enu) const {
  if (!position_in_enu.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const Stencil stencil = StencilAt(fields_->grid, position_in_enu, fields_->decorrelation_m);
  const double rho = options_.shadowing_correlation;
  const double sigma_db =
      cells_.at(cell_index).shadowing_sigma_db.value_or(options_.shadowing_sigma_db);
  return sigma_db * (std::sqrt(rho) * Interpolate(fields_->common, stencil) +
                     std::sqrt(1.0 - rho) * Interpolate(fields_->own[cell_index], stencil));
}

double RadioSimulator::TrueRssDbm(size_t cell_index, const Eigen::Vector2d& position_in_enu) const {
  return model_->MeanRssDbm(cells_.at(cell_index), position_in_enu, options_.receiver_height_m) +
         ShadowingDb(cell_index, position_in_enu);
}

Report RadioSimulator::MakeReport(const std::string& report_id,
                                  const Eigen::Vector2d& position_in_enu, Random& random) const {
  std::vector<std::pair<double, size_t>> heard;  // (rss_dbm, cell index)
  for (size_t i = 0; i < cells_.size(); ++i) {
    double rss_dbm = TrueRssDbm(i, position_in_enu);
    if (options_.fading_sigma_db > 0.0) rss_dbm += random.Normal(0.0, options_.fading_sigma_db);
    if (rss_dbm >= options_.sensitivity_dbm) heard.emplace_back(rss_dbm, i);
  }
  std::sort(heard.begin(), heard.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  if (heard.size() > static_cast<size_t>(options_.max_cells_per_report)) {
    heard.resize(options_.max_cells_per_report);
  }
  Report report;
  report.report_id = report_id;
  // Reported levels are sensitivity + k * step, k = 0 .. top (RxLev 0 .. 63
  // by default): anchored at the sensitivity, a heard cell never rounds below
  // it, and clipping at the top level keeps saturated values on the grid too.
  // Both maps are monotone, so the report stays sorted.
  const double step_db = options_.quantization_step_db;
  const double sensitivity_dbm = options_.sensitivity_dbm;
  const double top_level =
      step_db > 0.0 ? std::floor((options_.saturation_dbm - sensitivity_dbm) / step_db + 1e-9)
                    : 0.0;
  for (const auto& [rss_dbm, index] : heard) {
    CellMeasurement measurement;
    measurement.cell_id = cells_[index].cell_id;
    if (step_db > 0.0) {
      const double level = std::min(std::round((rss_dbm - sensitivity_dbm) / step_db), top_level);
      measurement.rss_dbm = sensitivity_dbm + level * step_db;
    } else {
      measurement.rss_dbm = std::min(rss_dbm, options_.saturation_dbm);
    }
    report.cells.push_back(std::move(measurement));
  }
  return report;
}

void WriteCellsCsv(const std::string& path, const std::vector<CellRecord>& cells) {
  const bool antennas = std::any_of(cells.begin(), cells.end(), [](const CellRecord& cell) {
    return cell.azimuth_deg.has_value() || cell.beamwidth_deg.has_value();
  });
  std::string text = "cell_id,lat,lon,height_m,ref_power_dbm,path_loss_exponent";
  text += antennas ? ",azimuth_deg,beamwidth_deg\n" : "\n";
  for (const CellRecord& cell : cells) {
    text += CsvField(cell.cell_id);
    AppendOptional(&text, cell.position.lat_deg);
    AppendOptional(&text, cell.position.lon_deg);
    AppendOptional(&text, cell.height_m);
    AppendOptional(&text, cell.ref_power_dbm);
    AppendOptional(&text, cell.path_loss_exponent);
    if (antennas) {
      AppendOptional(&text, cell.azimuth_deg);
      AppendOptional(&text, cell.beamwidth_deg);
    }
    text += '\n';
  }
  WriteFileAtomically(path, text);
}

void WriteReportsCsv(const std::string& path, const std::vector<Report>& reports) {
  bool tracks = false;
  bool times = false;
  bool timing_advances = false;
  for (const Report& report : reports) {
    tracks = tracks || report.track_id.has_value();
    times = times || report.time_s.has_value();
    for (const CellMeasurement& cell : report.cells) {
      timing_advances = timing_advances || cell.timing_advance.has_value();
    }
  }
  std::string text = "report_id,cell_id,rss_dbm";
  if (tracks) text += ",track_id";
  if (times) text += ",time_s";
  if (timing_advances) text += ",timing_advance";
  text += '\n';
  for (const Report& report : reports) {
    for (const CellMeasurement& cell : report.cells) {
      text += CsvField(report.report_id) + ',' + CsvField(cell.cell_id) + ',';
      AppendShortest(&text, cell.rss_dbm);
      if (tracks) text += ',' + CsvField(report.track_id.value_or(""));
      if (times) AppendOptional(&text, report.time_s);
      if (timing_advances) {
        text += ',';
        if (cell.timing_advance) text += std::to_string(*cell.timing_advance);
      }
      text += '\n';
    }
  }
  WriteFileAtomically(path, text);
}

}  // namespace bimodal
