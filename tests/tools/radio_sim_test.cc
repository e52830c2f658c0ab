#include "tools/sim/radio_sim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "shared/tables/cells.h"
#include "shared/tables/csv.h"
#include "shared/tables/reports.h"
#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"
#include "tests/helpers/random.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

// Statistical checks allow kSigmas standard errors (two-sided 6e-5 each);
// every standard error is derived beside its check. The seeds are fixed
// (TestSeed hashes the test's name; the shared field below has a constant),
// so the outcome is reproducible; the checks also passed with 30 other seeds.
constexpr double kSigmas = 4.0;

const Geodetic kOrigin{43.4723, -80.5449, 0.0};

RadioCell MakeCell(const std::string& id, const Eigen::Vector2d& position_in_enu, double height_m,
                   double ref_power_dbm, double path_loss_exponent) {
  RadioCell cell;
  cell.cell_id = id;
  cell.position_in_enu = position_in_enu;
  cell.height_m = height_m;
  cell.ref_power_dbm = ref_power_dbm;
  cell.path_loss_exponent = path_loss_exponent;
  return cell;
}

RadioSimOptions SquareArea(double half_side_m) {
  RadioSimOptions options;
  options.area_min_in_enu = Eigen::Vector2d::Constant(-half_side_m);
  options.area_max_in_enu = Eigen::Vector2d::Constant(half_side_m);
  options.area_margin_m = 0.0;
  return options;
}

// A square lattice over [-half_side, half_side]^2 with `spacing_m`, each
// point moved by up to `jitter_m` in x and y so that the points fall
// anywhere within the field's grid cells, not at a few fixed offsets.
std::vector<Eigen::Vector2d> Lattice(double half_side_m, double spacing_m, double jitter_m,
                                     Random& random) {
  std::vector<Eigen::Vector2d> points;
  for (double y = -half_side_m + spacing_m / 2; y < half_side_m; y += spacing_m) {
    for (double x = -half_side_m + spacing_m / 2; x < half_side_m; x += spacing_m) {
      points.emplace_back(x + random.Uniform(0.0, jitter_m), y + random.Uniform(0.0, jitter_m));
    }
  }
  return points;
}

// kappa = sum over lattice offsets k of exp(-power * r_k / D), r_k the
// smallest distance two points k apart can have after jitter. With power 1
// it is the largest row sum of the samples' correlation matrix C, which bounds
// its largest eigenvalue: Var(sum a_i x_i) = a' C a sigma^2 <= kappa |a|^2
// sigma^2 for any weights a, so the mean and least-squares fits of N lattice
// samples have at most kappa times the variance of N independent ones. With
// power 2 it is the same for products and squares of Gaussian samples (their
// covariances are c^2 by Isserlis), i.e. for variances and correlations.
double LatticeKappa(double spacing_m, double jitter_m, double decorrelation_m, double power) {
  double kappa = 0.0;
  for (int i = -60; i <= 60; ++i) {
    for (int j = -60; j <= 60; ++j) {
      const double r_m =
          (i == 0 && j == 0)
              ? 0.0
              : std::max(spacing_m * std::hypot(i, j) - std::sqrt(2.0) * jitter_m, 0.0);
      kappa += std::exp(-power * r_m / decorrelation_m);
    }
  }
  return kappa;
}

// Correlation of zero-mean samples, the mean being known: sum ab / sqrt(sum
// a^2 sum b^2). Its standard error for N independent Gaussian pairs is
// (1 - rho^2) / sqrt(N) (Fisher 1915), as for Pearson's.
struct CorrelationSum {
  double ab = 0.0, aa = 0.0, bb = 0.0;
  double n = 0.0;
  void Add(double a, double b) {
    ab += a * b;
    aa += a * a;
    bb += b * b;
    n += 1.0;
  }
  double Value() const { return ab / std::sqrt(aa * bb); }
};

// Least-squares line y = intercept + slope x; sxx = sum (x - mean x)^2.
struct LineFit {
  double slope = 0.0, intercept = 0.0, sxx = 0.0;
};

LineFit FitLine(const std::vector<double>& xs, const std::vector<double>& ys) {
  const double n = static_cast<double>(xs.size());
  double mean_x = 0.0, mean_y = 0.0;
  for (size_t k = 0; k < xs.size(); ++k) {
    mean_x += xs[k] / n;
    mean_y += ys[k] / n;
  }
  LineFit fit;
  double sxy = 0.0;
  for (size_t k = 0; k < xs.size(); ++k) {
    fit.sxx += (xs[k] - mean_x) * (xs[k] - mean_x);
    sxy += (xs[k] - mean_x) * (ys[k] - mean_y);
  }
  fit.slope = sxy / fit.sxx;
  fit.intercept = mean_y - fit.slope * mean_x;
  return fit;
}

// --- 1. The shadowing field.

// Eight cells with independent fields (rho = 0) over an 8 km square: D = 50 m
// gives ~25000 D^2 of area, so thousands of independent samples per field.
// Cell 3 has its own sigma, which must override the options' 6 dB.
constexpr double kFieldHalfSideM = 4000.0;
constexpr double kOwnSigmaDb = 3.0;

const RadioSimulator& IndependentFields() {
  static const RadioSimulator simulator = [] {
    RadioSimOptions options = SquareArea(kFieldHalfSideM);
    options.shadowing_correlation = 0.0;
    std::vector<RadioCell> cells;
    for (int i = 0; i < 8; ++i) {
      cells.push_back(MakeCell("c" + std::to_string(i), Eigen::Vector2d(400.0 * i - 1400.0, 150.0),
                               25.0 + i, 15.0 - 0.5 * i, 3.0 + 0.1 * i));
    }
    cells[0].position_in_enu = Eigen::Vector2d::Zero();
    cells[3].shadowing_sigma_db = kOwnSigmaDb;
    return RadioSimulator(cells, std::make_shared<LogDistanceModel>(), options, 20240611);
  }();
  return simulator;
}

double SigmaOf(const RadioSimulator& simulator, size_t cell) {
  return simulator.cells()[cell].shadowing_sigma_db.value_or(
      simulator.options().shadowing_sigma_db);
}

TEST(ShadowingField, HasZeroMeanAndTheConfiguredSigma) {
  const RadioSimulator& simulator = IndependentFields();
  Random random = testing::TestRandom();
  // Points 2.5 D apart (jittered by a grid step): 64 x 64 per field.
  const double spacing_m = 125.0;
  const double jitter_m = 10.0;
  const std::vector<Eigen::Vector2d> points = Lattice(kFieldHalfSideM, spacing_m, jitter_m, random);
  double sum = 0.0, sum_squares = 0.0, own_squares = 0.0, count = 0.0;
  for (size_t cell = 0; cell < simulator.cells().size(); ++cell) {
    const double sigma_db = SigmaOf(simulator, cell);
    for (const Eigen::Vector2d& point : points) {
      const double shadowing_db = simulator.ShadowingDb(cell, point);
      if (cell == 3) own_squares += shadowing_db * shadowing_db;
      sum += shadowing_db / sigma_db;
      sum_squares += (shadowing_db / sigma_db) * (shadowing_db / sigma_db);
      count += 1.0;
    }
  }
  const double n = static_cast<double>(points.size());
  const double d = simulator.options().decorrelation_distance_m;
  const double kappa1 = LatticeKappa(spacing_m, jitter_m, d, 1.0);  // 1.7
  const double kappa2 = LatticeKappa(spacing_m, jitter_m, d, 2.0);  // 1.05
  // Normalised by each cell's sigma: the 8 fields are independent, so the
  // mean of all values has SE sqrt(kappa1 / count) and the standard deviation
  // SE sqrt(kappa2 / (2 count)) (Var s^2 = 2 sigma^4 kappa2 / count).
  const double mean = sum / count;
  const double std_dev = std::sqrt(sum_squares / count);
  EXPECT_NEAR(mean, 0.0, kSigmas * std::sqrt(kappa1 / count));
  EXPECT_NEAR(std_dev, 1.0, kSigmas * std::sqrt(kappa2 / (2.0 * count)));
  // The cell with its own sigma alone: SE sigma sqrt(kappa2 / (2 n)).
  const double own_std_db = std::sqrt(own_squares / n);
  EXPECT_NEAR(own_std_db, kOwnSigmaDb, kSigmas * kOwnSigmaDb * std::sqrt(kappa2 / (2.0 * n)));
  // Two independent cells at one place: correlation 0, SE sqrt(kappa2 / n).
  CorrelationSum cross;
  for (const Eigen::Vector2d& point : points) {
    cross.Add(simulator.ShadowingDb(0, point), simulator.ShadowingDb(1, point));
  }
  EXPECT_NEAR(cross.Value(), 0.0, kSigmas * std::sqrt(kappa2 / n));
  std::printf(
      "shadowing: mean %.4f sigma (tol %.4f), std %.4f sigma (tol %.4f), own %.3f dB, "
      "cross %.4f, N %.0f\n",
      mean, kSigmas * std::sqrt(kappa1 / count), std_dev,
      kSigmas * std::sqrt(kappa2 / (2.0 * count)), own_std_db, cross.Value(), count);
}

TEST(ShadowingField, AutocorrelationFollowsGudmundson) {
  const RadioSimulator& simulator = IndependentFields();
  Random random = testing::TestRandom();
  const double d = simulator.options().decorrelation_distance_m;
  const double spacing_m = 125.0;
  const double jitter_m = 10.0;
  const std::vector<Eigen::Vector2d> points =
      Lattice(kFieldHalfSideM - 2.0 * d, spacing_m, jitter_m, random);
  // The interpolated field's correlation is within 0.007 of exp(-lag / D)
  // beyond two grid steps (radio_sim.cc, StencilAt); the rest is sampling
  // error: (1 - rho^2) / sqrt(N_eff) with N_eff = 8 N / kappa1, on the safe
  // side: products of pairs mostly correlate like c^2 (kappa2), not c.
  const double kappa1 = LatticeKappa(spacing_m, jitter_m, d, 1.0);
  const double interpolation_bias = 0.007;
  for (const double lag : {0.5, 1.0, 2.0}) {
    CorrelationSum sum;
    for (size_t cell = 0; cell < simulator.cells().size(); ++cell) {
      for (const Eigen::Vector2d& point : points) {
        const double angle = random.Uniform(0.0, 2.0 * M_PI);
        const Eigen::Vector2d other =
            point + lag * d * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        sum.Add(simulator.ShadowingDb(cell, point), simulator.ShadowingDb(cell, other));
      }
    }
    const double expected = std::exp(-lag);
    const double tolerance =
        interpolation_bias + kSigmas * (1.0 - expected * expected) * std::sqrt(kappa1 / sum.n);
    EXPECT_NEAR(sum.Value(), expected, tolerance) << "lag " << lag << " D";
    std::printf("autocorrelation at %.1f D: %.4f, exp %.4f, tol %.4f\n", lag, sum.Value(), expected,
                tolerance);
  }
}

TEST(ShadowingField, CellsCorrelateWithRho) {
  // The default rho = 0.5 between three cells; a 6 km square sampled every
  // D / 2: the samples correlate, which kappa2 (6.5 here) accounts for exactly.
  RadioSimOptions options = SquareArea(3000.0);
  ASSERT_EQ(options.shadowing_correlation, 0.5);
  std::vector<RadioCell> cells;
  for (int i = 0; i < 3; ++i) {
    cells.push_back(
        MakeCell("c" + std::to_string(i), Eigen::Vector2d(500.0 * i, 0.0), 30.0, 15.0, 3.5));
  }
  const RadioSimulator simulator(cells, std::make_shared<LogDistanceModel>(), options,
                                 testing::TestSeed());
  Random random = testing::TestRandom();
  const double spacing_m = 25.0;
  const std::vector<Eigen::Vector2d> points = Lattice(3000.0, spacing_m, 0.0, random);
  const double rho = options.shadowing_correlation;
  const double kappa2 = LatticeKappa(spacing_m, 0.0, options.decorrelation_distance_m, 2.0);
  const double tolerance =
      kSigmas * (1.0 - rho * rho) * std::sqrt(kappa2 / static_cast<double>(points.size()));
  for (const auto& [a, b] : {std::pair(0, 1), std::pair(0, 2), std::pair(1, 2)}) {
    CorrelationSum sum;
    for (const Eigen::Vector2d& point : points) {
      sum.Add(simulator.ShadowingDb(a, point), simulator.ShadowingDb(b, point));
    }
    EXPECT_NEAR(sum.Value(), rho, tolerance) << "cells " << a << ", " << b;
    std::printf("cross-correlation %d-%d: %.4f, rho %.2f, tol %.4f\n", a, b, sum.Value(), rho,
                tolerance);
  }
}

TEST(ShadowingField, IsContinuousAcrossGridCells) {
  // A discontinuity (a wrong node or weight at a cell edge) would jump by
  // ~sigma; the exponential process itself moves 0.04 dB (1 sigma) per mm.
  const std::vector<RadioCell> cells = {MakeCell("a", Eigen::Vector2d::Zero(), 30.0, 15.0, 3.5)};
  const RadioSimulator simulator(cells, std::make_shared<LogDistanceModel>(), RadioSimOptions(),
                                 testing::TestSeed());
  const Eigen::Vector2d start(-123.4, 56.7);
  const Eigen::Vector2d direction = Eigen::Vector2d(1.0, 0.37).normalized();
  double previous = simulator.ShadowingDb(0, start);
  double largest_step_db = 0.0;
  for (int k = 1; k <= 200000; ++k) {  // 200 m in 1 mm steps, ~20 grid cells each way
    const double value = simulator.ShadowingDb(0, start + 1e-3 * k * direction);
    largest_step_db = std::max(largest_step_db, std::abs(value - previous));
    previous = value;
  }
  EXPECT_LT(largest_step_db, 1.0);
}

// --- 2. Path loss.

TEST(RadioSimulator, WithoutShadowingThePowerFallsWithTheCellsExponent) {
  RadioSimOptions options;
  options.shadowing_sigma_db = 0.0;
  const EnuFrame frame(kOrigin);
  const CellLayout layout = MakeCellLayout(options, frame, testing::TestSeed());
  const RadioSimulator simulator(layout.cells, std::make_shared<LogDistanceModel>(), options,
                                 testing::TestSeed(1));
  for (size_t i = 0; i < layout.cells.size(); ++i) {
    const RadioCell& cell = layout.cells[i];
    // Least squares of RSS on log10(3D distance) over 10 m .. 10 km.
    std::vector<double> xs, ys;
    for (double exponent = 1.0; exponent <= 4.0; exponent += 0.1) {
      const double ground_m = std::pow(10.0, exponent);
      const Eigen::Vector2d position = cell.position_in_enu + ground_m * Eigen::Vector2d(0.6, -0.8);
      EXPECT_EQ(simulator.ShadowingDb(i, position), 0.0);
      xs.push_back(std::log10(std::hypot(ground_m, cell.height_m - options.receiver_height_m)));
      ys.push_back(simulator.TrueRssDbm(i, position));
    }
    const LineFit fit = FitLine(xs, ys);
    EXPECT_NEAR(fit.slope, -10.0 * *cell.path_loss_exponent, 1e-9) << cell.cell_id;
    EXPECT_NEAR(fit.intercept, *cell.ref_power_dbm, 1e-9) << cell.cell_id;
  }
}

TEST(RadioSimulator, ShadowingDoesNotBiasThePathLossSlope) {
  // One cell (n = 3) amid a 6 km square, sampled on a jittered lattice 50 m
  // apart, at least 100 m from the mast. The residuals are the shadowing, so
  // Var(slope) <= sigma^2 kappa1 / Sxx (see LatticeKappa).
  const double half_side_m = 3000.0;
  const std::vector<RadioCell> cells = {MakeCell("a", Eigen::Vector2d(0.0, 0.0), 30.0, 12.0, 3.0)};
  const RadioSimulator simulator(cells, std::make_shared<LogDistanceModel>(),
                                 SquareArea(half_side_m), testing::TestSeed());
  const RadioCell& cell = simulator.cells()[0];
  Random random = testing::TestRandom();
  const double spacing_m = 50.0;
  const double jitter_m = 10.0;
  std::vector<double> xs, ys;
  for (const Eigen::Vector2d& point : Lattice(half_side_m, spacing_m, jitter_m, random)) {
    const double ground_m = (point - cell.position_in_enu).norm();
    if (ground_m < 100.0) continue;
    xs.push_back(
        std::log10(std::hypot(ground_m, cell.height_m - simulator.options().receiver_height_m)));
    ys.push_back(simulator.TrueRssDbm(0, point));
  }
  const LineFit fit = FitLine(xs, ys);
  const double kappa1 =
      LatticeKappa(spacing_m, jitter_m, simulator.options().decorrelation_distance_m, 1.0);
  const double tolerance = kSigmas * SigmaOf(simulator, 0) * std::sqrt(kappa1 / fit.sxx);
  EXPECT_NEAR(fit.slope, -10.0 * *cell.path_loss_exponent, tolerance);
  std::printf("slope with shadowing: %.3f dB/decade, expected %.1f, tol %.3f\n", fit.slope,
              -10.0 * *cell.path_loss_exponent, tolerance);
}

// --- 3. Measurement reports.

// The value a report gives for a power before quantisation (radio_sim.h): the
// level sensitivity + k step nearest to it, at most the top level at or below
// saturation; unrounded but clipped when the step is 0.
double ExpectedValueDbm(const RadioSimOptions& options, double rss_dbm) {
  const double step_db = options.quantization_step_db;
  if (step_db == 0.0) return std::min(rss_dbm, options.saturation_dbm);
  const double top =
      std::floor((options.saturation_dbm - options.sensitivity_dbm) / step_db + 1e-9);
  return options.sensitivity_dbm +
         step_db * std::min(std::round((rss_dbm - options.sensitivity_dbm) / step_db), top);
}

TEST(MakeReport, HoldsTheStrongestHeardCellsOnTheLevelGrid) {
  RadioSimOptions defaults;  // 1 dB steps, -110 .. -47 dBm, 7 cells
  RadioSimOptions coarse;    // 3 dB steps from -110.5: the top level is -47.5
  coarse.quantization_step_db = 3.0;
  coarse.sensitivity_dbm = -110.5;
  coarse.max_cells_per_report = 3;
  RadioSimOptions unrounded;
  unrounded.quantization_step_db = 0.0;
  const EnuFrame frame(kOrigin);
  for (const RadioSimOptions& options : {defaults, coarse, unrounded}) {
    SCOPED_TRACE("step " + std::to_string(options.quantization_step_db));
    const CellLayout layout = MakeCellLayout(options, frame, testing::TestSeed());
    const RadioSimulator simulator(layout.cells, std::make_shared<LogDistanceModel>(), options,
                                   testing::TestSeed(1));
    Random random = testing::TestRandom(2);
    // From the masts' feet (saturated) to 6 km away (nothing heard).
    std::vector<Eigen::Vector2d> positions;
    for (const RadioCell& cell : layout.cells) positions.push_back(cell.position_in_enu);
    for (double y = -6000.0; y <= 6000.0; y += 120.0) {
      for (double x = -6000.0; x <= 6000.0; x += 120.0) positions.emplace_back(x, y);
    }
    int sizes[3] = {0, 0, 0};  // reports with 0, 1, 2 cells
    int capped = 0;
    int saturated = 0;
    for (const Eigen::Vector2d& position : positions) {
      const Report report = simulator.MakeReport("r", position, random);
      EXPECT_EQ(report.report_id, "r");
      // What the report must be: the cells at or above the sensitivity,
      // strongest first, at most max_cells_per_report of them.
      std::vector<std::pair<double, size_t>> expected;
      for (size_t i = 0; i < layout.cells.size(); ++i) {
        const double rss_dbm = simulator.TrueRssDbm(i, position);
        if (rss_dbm >= options.sensitivity_dbm) expected.emplace_back(rss_dbm, i);
      }
      std::sort(expected.begin(), expected.end(), std::greater<>());
      const size_t heard = expected.size();
      expected.resize(std::min(heard, static_cast<size_t>(options.max_cells_per_report)));
      ASSERT_EQ(report.cells.size(), expected.size());
      if (report.cells.size() < 3) ++sizes[report.cells.size()];
      if (heard > expected.size()) ++capped;
      for (size_t k = 0; k < report.cells.size(); ++k) {
        const double value_dbm = report.cells[k].rss_dbm;
        EXPECT_EQ(report.cells[k].cell_id, layout.cells[expected[k].second].cell_id);
        EXPECT_NEAR(value_dbm, ExpectedValueDbm(options, expected[k].first), 1e-9);
        EXPECT_GE(value_dbm, options.sensitivity_dbm);
        EXPECT_LE(value_dbm, options.saturation_dbm);
        if (options.quantization_step_db > 0.0) {
          const double level = (value_dbm - options.sensitivity_dbm) / options.quantization_step_db;
          EXPECT_NEAR(level, std::round(level), 1e-9) << value_dbm;
        }
        if (k > 0) {
          EXPECT_LE(value_dbm, report.cells[k - 1].rss_dbm);
        }
        if (expected[k].first > options.saturation_dbm) ++saturated;
        EXPECT_FALSE(report.cells[k].timing_advance.has_value());
      }
    }
    // Every kind of report the format allows did occur.
    EXPECT_GT(sizes[0], 0) << "no empty report";
    EXPECT_GT(sizes[1], 0) << "no one-cell report";
    EXPECT_GT(sizes[2], 0) << "no two-cell report";
    EXPECT_GT(capped, 0) << "max_cells_per_report never limited a report";
    EXPECT_GT(saturated, 0) << "no saturated value";
  }
}

TEST(MakeReport, FadingHasTheConfiguredSigma) {
  RadioSimOptions options;
  options.fading_sigma_db = 4.0;
  options.shadowing_sigma_db = 0.0;  // keeps the place at the model's mean
  const std::vector<RadioCell> cells = {MakeCell("only", Eigen::Vector2d::Zero(), 30.0, 15.0, 3.5)};
  const RadioSimulator simulator(cells, std::make_shared<LogDistanceModel>(), options,
                                 testing::TestSeed());
  // 300 m away: -71.8 dBm, 9.5 fading sigmas above -110 and 6.2 below -47.
  const Eigen::Vector2d position(180.0, -240.0);
  const double true_dbm = simulator.TrueRssDbm(0, position);
  ASSERT_GT(true_dbm, options.sensitivity_dbm + 5.0 * options.fading_sigma_db);
  ASSERT_LT(true_dbm, options.saturation_dbm - 5.0 * options.fading_sigma_db);
  Random random = testing::TestRandom();
  const int n = 20000;
  double sum = 0.0, sum_squares = 0.0;
  for (int k = 0; k < n; ++k) {
    const Report report = simulator.MakeReport(std::to_string(k), position, random);
    ASSERT_EQ(report.cells.size(), 1u);
    const double error_db = report.cells[0].rss_dbm - true_dbm;
    sum += error_db;
    sum_squares += error_db * error_db;
  }
  // Rounding to 1 dB adds step^2 / 12 to the variance (Sheppard 1898) and,
  // with sigma 4 times the step, no measurable bias. SE of the mean sd /
  // sqrt(n), of the standard deviation sd / sqrt(2 n).
  const double expected_sd_db = std::sqrt(16.0 + 1.0 / 12.0);
  const double mean_db = sum / n;
  const double sd_db = std::sqrt(sum_squares / n - mean_db * mean_db);
  EXPECT_NEAR(mean_db, 0.0, kSigmas * expected_sd_db / std::sqrt(n));
  EXPECT_NEAR(sd_db, expected_sd_db, kSigmas * expected_sd_db / std::sqrt(2.0 * n));
  std::printf("fading: mean %.4f dB, sd %.4f dB, expected %.4f\n", mean_db, sd_db, expected_sd_db);
}

TEST(MakeReport, TiesKeepCellOrder) {
  RadioSimOptions options;
  options.shadowing_sigma_db = 0.0;  // two identical cells at one mast: equal powers
  const std::vector<RadioCell> cells = {MakeCell("z", Eigen::Vector2d::Zero(), 30.0, 15.0, 3.5),
                                        MakeCell("a", Eigen::Vector2d::Zero(), 30.0, 15.0, 3.5)};
  const RadioSimulator simulator(cells, std::make_shared<LogDistanceModel>(), options, 1);
  Random random(1);
  const Report report = simulator.MakeReport("r", Eigen::Vector2d(400.0, 0.0), random);
  ASSERT_EQ(report.cells.size(), 2u);
  EXPECT_EQ(report.cells[0].cell_id, "z");
  EXPECT_EQ(report.cells[1].cell_id, "a");
  EXPECT_EQ(report.cells[0].rss_dbm, report.cells[1].rss_dbm);
}

// --- 4. Cell layout.

TEST(MakeCellLayout, PlacesSitesApartInTheGrownAreaWithinTheOptions) {
  RadioSimOptions options;
  options.num_cells = 15;
  options.area_min_in_enu = Eigen::Vector2d(-300.0, 100.0);
  options.area_max_in_enu = Eigen::Vector2d(700.0, 400.0);
  options.area_margin_m = 400.0;
  options.min_site_spacing_m = 250.0;
  options.antenna_height_min_m = 20.04;  // not on the 0.1 m grid the values are rounded to
  options.antenna_height_max_m = 31.96;
  const EnuFrame frame(kOrigin);
  const CellLayout layout = MakeCellLayout(options, frame, testing::TestSeed());
  ASSERT_EQ(layout.records.size(), 15u);
  ASSERT_EQ(layout.cells.size(), 15u);
  std::set<std::string> ids;
  // Lat/lon are rounded to 1e-9 degrees: sites move by up to 0.1 mm.
  const double rounding_m = 1e-3;
  double height_sum = 0.0, height_squares = 0.0;
  for (size_t i = 0; i < layout.cells.size(); ++i) {
    const CellRecord& record = layout.records[i];
    const RadioCell& cell = layout.cells[i];
    SCOPED_TRACE(record.cell_id);
    ids.insert(record.cell_id);
    EXPECT_EQ(cell.cell_id, record.cell_id);
    EXPECT_LT((frame.ToEnu(record.position).head<2>() - cell.position_in_enu).norm(), 1e-6);
    EXPECT_EQ(record.position.alt_m, 0.0);
    for (int axis = 0; axis < 2; ++axis) {
      EXPECT_GE(cell.position_in_enu[axis],
                options.area_min_in_enu[axis] - options.area_margin_m - rounding_m);
      EXPECT_LE(cell.position_in_enu[axis],
                options.area_max_in_enu[axis] + options.area_margin_m + rounding_m);
    }
    for (size_t j = 0; j < i; ++j) {
      EXPECT_GE((cell.position_in_enu - layout.cells[j].position_in_enu).norm(),
                options.min_site_spacing_m - rounding_m);
    }
    ASSERT_TRUE(record.height_m && record.ref_power_dbm && record.path_loss_exponent);
    EXPECT_EQ(cell.height_m, *record.height_m);
    EXPECT_GE(cell.height_m, options.antenna_height_min_m);
    EXPECT_LE(cell.height_m, options.antenna_height_max_m);
    height_sum += cell.height_m;
    height_squares += cell.height_m * cell.height_m;
    // P0 to 0.1 dB and n to 0.01, within mean +- spread up to that rounding.
    EXPECT_NEAR(*cell.ref_power_dbm, options.ref_power_mean_dbm,
                options.ref_power_spread_db + 0.05 + 1e-9);
    EXPECT_NEAR(*cell.path_loss_exponent, options.path_loss_exponent_mean,
                options.path_loss_exponent_spread + 0.005 + 1e-9);
    EXPECT_NEAR(*record.ref_power_dbm * 10.0, std::round(*record.ref_power_dbm * 10.0), 1e-6);
    EXPECT_NEAR(*record.path_loss_exponent * 100.0, std::round(*record.path_loss_exponent * 100.0),
                1e-6);
    EXPECT_FALSE(cell.azimuth_deg.has_value());  // omnidirectional
  }
  EXPECT_EQ(ids.size(), 15u);
  // Heights are drawn, not constant: uniform over 11.92 m has sd 3.4 m.
  const double height_sd_m = std::sqrt(height_squares / 15.0 - std::pow(height_sum / 15.0, 2));
  EXPECT_GT(height_sd_m, 1.0);

  // Bounds finer than the rounding: every height must still be within them.
  options.antenna_height_min_m = 20.04;
  options.antenna_height_max_m = 20.06;
  for (const RadioCell& cell : MakeCellLayout(options, frame, testing::TestSeed(1)).cells) {
    EXPECT_GE(cell.height_m, 20.04);
    EXPECT_LE(cell.height_m, 20.06);
  }
}

TEST(MakeCellLayout, RefusesSitesThatDoNotFit) {
  RadioSimOptions options;
  options.num_cells = 40;
  options.min_site_spacing_m = 600.0;  // at most ~9 fit in 1.5 km x 1.5 km
  try {
    MakeCellLayout(options, EnuFrame(kOrigin), testing::TestSeed());
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("min_site_spacing_m"), std::string::npos)
        << error.what();
  }
}

// --- 5. Determinism.

TEST(RadioSimulator, IsDeterministicInItsSeeds) {
  RadioSimOptions options;
  options.fading_sigma_db = 3.0;
  const EnuFrame frame(kOrigin);
  const uint64_t seed = testing::TestSeed();
  const CellLayout a = MakeCellLayout(options, frame, seed);
  const CellLayout b = MakeCellLayout(options, frame, seed);
  const CellLayout other = MakeCellLayout(options, frame, seed + 1);
  ASSERT_EQ(a.records.size(), b.records.size());
  int moved = 0;
  for (size_t i = 0; i < a.records.size(); ++i) {
    const CellRecord& x = a.records[i];
    const CellRecord& y = b.records[i];
    EXPECT_TRUE(x.cell_id == y.cell_id && x.position.lat_deg == y.position.lat_deg &&
                x.position.lon_deg == y.position.lon_deg && x.height_m == y.height_m &&
                x.ref_power_dbm == y.ref_power_dbm && x.path_loss_exponent == y.path_loss_exponent)
        << x.cell_id;
    EXPECT_EQ(a.cells[i].position_in_enu, b.cells[i].position_in_enu);
    if (a.cells[i].position_in_enu != other.cells[i].position_in_enu) ++moved;
  }
  EXPECT_EQ(moved, static_cast<int>(a.records.size()));

  const auto model = std::make_shared<LogDistanceModel>();
  const RadioSimulator first(a.cells, model, options, seed);
  const RadioSimulator second(a.cells, model, options, seed);
  const RadioSimulator reseeded(a.cells, model, options, seed + 1);
  Random points = testing::TestRandom();
  Random random_first(7), random_second(7), random_reseeded(7);
  int differing_fields = 0;
  int differing_reports = 0;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector2d position(points.Uniform(-800.0, 800.0), points.Uniform(-800.0, 800.0));
    for (size_t i = 0; i < a.cells.size(); ++i) {
      EXPECT_EQ(first.ShadowingDb(i, position), second.ShadowingDb(i, position));
      if (first.ShadowingDb(i, position) != reseeded.ShadowingDb(i, position)) {
        ++differing_fields;
      }
    }
    const Report one = first.MakeReport("r", position, random_first);
    const Report two = second.MakeReport("r", position, random_second);
    const Report three = reseeded.MakeReport("r", position, random_reseeded);
    ASSERT_EQ(one.cells.size(), two.cells.size());
    for (size_t c = 0; c < one.cells.size(); ++c) {
      EXPECT_EQ(one.cells[c].cell_id, two.cells[c].cell_id);
      EXPECT_EQ(one.cells[c].rss_dbm, two.cells[c].rss_dbm);
    }
    const bool same = one.cells.size() == three.cells.size() &&
                      std::equal(one.cells.begin(), one.cells.end(), three.cells.begin(),
                                 [](const CellMeasurement& x, const CellMeasurement& y) {
                                   return x.cell_id == y.cell_id && x.rss_dbm == y.rss_dbm;
                                 });
    if (!same) ++differing_reports;
  }
  EXPECT_EQ(differing_fields, 100 * static_cast<int>(a.cells.size()));
  EXPECT_GT(differing_reports, 90);
}

TEST(RadioSimulator, AddingCellsKeepsTheOtherCellsFields) {
  RadioSimOptions options;
  const auto model = std::make_shared<LogDistanceModel>();
  std::vector<RadioCell> cells = {MakeCell("a", Eigen::Vector2d(0.0, 0.0), 30.0, 15.0, 3.5),
                                  MakeCell("b", Eigen::Vector2d(300.0, 0.0), 30.0, 15.0, 3.5)};
  const RadioSimulator two(cells, model, options, testing::TestSeed());
  cells.push_back(MakeCell("c", Eigen::Vector2d(0.0, 300.0), 30.0, 15.0, 3.5));
  const RadioSimulator three(cells, model, options, testing::TestSeed());
  Random random = testing::TestRandom();
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector2d position(random.Uniform(-700.0, 700.0), random.Uniform(-700.0, 700.0));
    EXPECT_EQ(two.ShadowingDb(0, position), three.ShadowingDb(0, position));
    EXPECT_EQ(two.ShadowingDb(1, position), three.ShadowingDb(1, position));
  }
}

// --- 6. Writers, read back by the project's readers.

TEST(WriteCellsCsv, ReadsBackAsWritten) {
  const testing::TempDir dir;
  const EnuFrame frame(kOrigin);
  std::vector<CellRecord> records =
      MakeCellLayout(RadioSimOptions(), frame, testing::TestSeed()).records;
  const std::string plain = dir.File("cells.csv");
  WriteCellsCsv(plain, records);
  EXPECT_EQ(ReadCsvFile(plain).header(),
            (std::vector<std::string>{"cell_id", "lat", "lon", "height_m", "ref_power_dbm",
                                      "path_loss_exponent"}));
  // A sector cell with an id needing quotes, and a row without the optional values.
  CellRecord sector = records[0];
  sector.cell_id = "460-0-\"6188\",26050";
  sector.position.lat_deg = 43.123456789;
  sector.azimuth_deg = 120.5;
  sector.beamwidth_deg = 65.0;
  records.push_back(sector);
  CellRecord bare;
  bare.cell_id = "bare";
  bare.position = Geodetic{-33.8688, 151.2093, 0.0};
  records.push_back(bare);
  const std::string path = dir.File("sectors.csv");
  WriteCellsCsv(path, records);
  EXPECT_EQ(ReadCsvFile(path).header().size(), 8u);
  const std::vector<CellRecord> read = ReadCellsFile(path);
  ASSERT_EQ(read.size(), records.size());
  for (size_t i = 0; i < read.size(); ++i) {
    SCOPED_TRACE(records[i].cell_id);
    // Shortest round-trip decimals: the same doubles, not only close ones.
    EXPECT_EQ(read[i].cell_id, records[i].cell_id);
    EXPECT_EQ(read[i].position.lat_deg, records[i].position.lat_deg);
    EXPECT_EQ(read[i].position.lon_deg, records[i].position.lon_deg);
    EXPECT_EQ(read[i].height_m, records[i].height_m);
    EXPECT_EQ(read[i].ref_power_dbm, records[i].ref_power_dbm);
    EXPECT_EQ(read[i].path_loss_exponent, records[i].path_loss_exponent);
    EXPECT_EQ(read[i].azimuth_deg, records[i].azimuth_deg);
    EXPECT_EQ(read[i].beamwidth_deg, records[i].beamwidth_deg);
  }
  // And the localizer's cells from the file are the simulator's.
  const std::vector<RadioCell> cells = MakeRadioCells(read, frame, RadioCellsOptions());
  const std::vector<RadioCell> written = MakeRadioCells(records, frame, RadioCellsOptions());
  for (size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(cells[i].position_in_enu, written[i].position_in_enu);
  }
}

TEST(WriteReportsCsv, ReadsBackAsWritten) {
  const testing::TempDir dir;
  RadioSimOptions options;
  options.fading_sigma_db = 2.0;
  options.quantization_step_db = 0.0;  // full doubles must survive too
  const CellLayout layout = MakeCellLayout(options, EnuFrame(kOrigin), testing::TestSeed());
  const RadioSimulator simulator(layout.cells, std::make_shared<LogDistanceModel>(), options,
                                 testing::TestSeed(1));
  Random random = testing::TestRandom();
  std::vector<Report> reports;
  for (int k = 0; k < 20; ++k) {
    reports.push_back(simulator.MakeReport("r" + std::to_string(k),
                                           Eigen::Vector2d(50.0 * k - 500.0, 20.0 * k), random));
  }
  const std::string plain = dir.File("reports.csv");
  WriteReportsCsv(plain, reports);
  EXPECT_EQ(ReadCsvFile(plain).header(),
            (std::vector<std::string>{"report_id", "cell_id", "rss_dbm"}));
  // Track, time and timing advance where some reports have them; a report
  // without cells; ids needing quotes.
  reports[1].track_id = "walk, 1";
  reports[1].time_s = 1718000000.125;
  reports[1].cells[0].timing_advance = 3;
  reports[2].report_id = "\"quoted\"";
  reports[2].time_s = 0.1;
  Report empty;
  empty.report_id = "nothing heard";
  reports.push_back(empty);
  const std::string path = dir.File("tracks.csv");
  WriteReportsCsv(path, reports);
  EXPECT_EQ(ReadCsvFile(path).header(),
            (std::vector<std::string>{"report_id", "cell_id", "rss_dbm", "track_id", "time_s",
                                      "timing_advance"}));
  const std::vector<Report> read = ReadReportsFile(path);
  ASSERT_EQ(read.size(), reports.size() - 1);  // the empty report has no row
  for (size_t i = 0; i < read.size(); ++i) {
    SCOPED_TRACE(reports[i].report_id);
    EXPECT_EQ(read[i].report_id, reports[i].report_id);
    EXPECT_EQ(read[i].track_id, reports[i].track_id);
    EXPECT_EQ(read[i].time_s, reports[i].time_s);
    ASSERT_EQ(read[i].cells.size(), reports[i].cells.size());
    for (size_t c = 0; c < read[i].cells.size(); ++c) {
      EXPECT_EQ(read[i].cells[c].cell_id, reports[i].cells[c].cell_id);
      EXPECT_EQ(read[i].cells[c].rss_dbm, reports[i].cells[c].rss_dbm);
      EXPECT_EQ(read[i].cells[c].timing_advance, reports[i].cells[c].timing_advance);
    }
  }
}

// --- 7. Options.

TEST(RadioSimOptions, CheckNamesTheField) {
  EXPECT_NO_THROW(RadioSimOptions().Check());
  using testing::ExpectCheckFails;
  using O = RadioSimOptions;
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  ExpectCheckFails<O>([](O& o) { o.num_cells = 0; }, "num_cells");
  ExpectCheckFails<O>([](O& o) { o.area_max_in_enu.x() = o.area_min_in_enu.x(); },
                      "area_max_in_enu");
  ExpectCheckFails<O>([&](O& o) { o.area_min_in_enu.y() = nan; }, "area_max_in_enu");
  ExpectCheckFails<O>([](O& o) { o.area_margin_m = -1.0; }, "area_margin_m");
  ExpectCheckFails<O>([&](O& o) { o.area_margin_m = inf; }, "area_margin_m");
  ExpectCheckFails<O>([](O& o) { o.min_site_spacing_m = -1.0; }, "min_site_spacing_m");
  ExpectCheckFails<O>([](O& o) { o.antenna_height_min_m = -1.0; }, "antenna_height_min_m");
  ExpectCheckFails<O>([](O& o) { o.antenna_height_min_m = 50.0; }, "antenna_height_max_m");
  ExpectCheckFails<O>([&](O& o) { o.antenna_height_max_m = inf; }, "antenna_height_max_m");
  ExpectCheckFails<O>([&](O& o) { o.ref_power_mean_dbm = nan; }, "ref_power_mean_dbm");
  ExpectCheckFails<O>([](O& o) { o.ref_power_spread_db = -1.0; }, "ref_power_spread_db");
  ExpectCheckFails<O>([](O& o) { o.path_loss_exponent_spread = 3.5; }, "path_loss_exponent_spread");
  ExpectCheckFails<O>([](O& o) { o.path_loss_exponent_spread = -0.1; },
                      "path_loss_exponent_spread");
  ExpectCheckFails<O>([&](O& o) { o.path_loss_exponent_mean = nan; }, "path_loss_exponent_mean");
  ExpectCheckFails<O>([](O& o) { o.shadowing_sigma_db = -1.0; }, "shadowing_sigma_db");
  ExpectCheckFails<O>([](O& o) { o.shadowing_correlation = 1.1; }, "shadowing_correlation");
  ExpectCheckFails<O>([](O& o) { o.shadowing_correlation = -0.1; }, "shadowing_correlation");
  ExpectCheckFails<O>([&](O& o) { o.shadowing_correlation = nan; }, "shadowing_correlation");
  ExpectCheckFails<O>([](O& o) { o.decorrelation_distance_m = 0.0; }, "decorrelation_distance_m");
  ExpectCheckFails<O>([&](O& o) { o.decorrelation_distance_m = inf; }, "decorrelation_distance_m");
  ExpectCheckFails<O>([](O& o) { o.grid_spacing_per_decorrelation = 0.0; },
                      "grid_spacing_per_decorrelation");
  ExpectCheckFails<O>([](O& o) { o.grid_spacing_per_decorrelation = 0.6; },
                      "grid_spacing_per_decorrelation");
  ExpectCheckFails<O>([](O& o) { o.grid_padding_decorrelations = -1.0; },
                      "grid_padding_decorrelations");
  // A 100 km area at a 10 m step would be 10^8 nodes per field.
  ExpectCheckFails<O>([](O& o) { o.area_max_in_enu = Eigen::Vector2d(1e5, 1e5); },
                      "grid_spacing_per_decorrelation");
  ExpectCheckFails<O>([](O& o) { o.fading_sigma_db = -1.0; }, "fading_sigma_db");
  ExpectCheckFails<O>([&](O& o) { o.quantization_step_db = nan; }, "quantization_step_db");
  ExpectCheckFails<O>([](O& o) { o.sensitivity_dbm = -200.0; }, "sensitivity_dbm");
  ExpectCheckFails<O>([](O& o) { o.saturation_dbm = 5.0; }, "saturation_dbm");
  ExpectCheckFails<O>([](O& o) { o.sensitivity_dbm = o.saturation_dbm; }, "saturation_dbm");
  ExpectCheckFails<O>([](O& o) { o.max_cells_per_report = 0; }, "max_cells_per_report");
  ExpectCheckFails<O>([](O& o) { o.receiver_height_m = -1.0; }, "receiver_height_m");
}

TEST(RadioSimulator, RefusesBadOptionsAndAMissingModel) {
  const std::vector<RadioCell> cells = {MakeCell("a", Eigen::Vector2d::Zero(), 30.0, 15.0, 3.5)};
  RadioSimOptions bad;
  bad.decorrelation_distance_m = -5.0;
  EXPECT_THROW(RadioSimulator(cells, std::make_shared<LogDistanceModel>(), bad, 1), ConfigError);
  EXPECT_THROW(MakeCellLayout(bad, EnuFrame(kOrigin), 1), ConfigError);
  EXPECT_THROW(RadioSimulator(cells, nullptr, RadioSimOptions(), 1), ConfigError);
  // A position that is not finite has no shadowing; no report hears it.
  const RadioSimulator simulator(cells, std::make_shared<LogDistanceModel>(), RadioSimOptions(), 1);
  EXPECT_TRUE(std::isnan(simulator.ShadowingDb(0, Eigen::Vector2d(std::nan(""), 0.0))));
  Random random(1);
  EXPECT_TRUE(simulator.MakeReport("r", Eigen::Vector2d(0.0, INFINITY), random).cells.empty());
}

}  // namespace
}  // namespace bimodal
