// Radio learning from drive tests (issue 9) on a simulated drive test whose
// truth is known: the simulator's log-distance world with per-cell P0 and
// n, correlated shadowing, GSM's 2 dB steps, saturation, a sensitivity floor
// and the strongest six cells per report. Checks the censored calibration
// against the simulator's parameters and the heard-only fit's known bias,
// the fingerprint estimators against the baselines on held-out tracks, the
// fingerprint file, and the folds.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "localizer/fingerprint_estimators.h"
#include "localizer/radio_calibrate.h"
#include "localizer/radio_training.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/random.h"
#include "tools/sim/radio_sim.h"

namespace bimodal {
namespace {

using ::testing::HasSubstr;

// The fingerprint reader's errors name the file, the field (with its byte
// offset) and what is wrong.
template <typename Statement>
void ExpectFileError(Statement&& statement, const std::string& field, const std::string& text) {
  try {
    statement();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "fp.bin");
    EXPECT_THAT(error.field(), HasSubstr(field));
    EXPECT_THAT(error.message(), HasSubstr(text));
  }
}

constexpr double kExponent = 3.5;
constexpr double kSigmaDb = 6.0;

// 20 cells around a 1.2 km square, 40 straight tracks of 60 reports across
// it (a report every 10 m), as a drive test records them.
struct DriveTest {
  CellLayout layout;
  std::vector<Report> reports;
  std::vector<TruthRecord> truth;
};

const DriveTest& SimulatedDriveTest() {
  static const DriveTest* test = [] {
    auto* out = new DriveTest;
    RadioSimOptions options;
    options.num_cells = 20;
    options.area_min_in_enu = Eigen::Vector2d(-600.0, -600.0);
    options.area_max_in_enu = Eigen::Vector2d(600.0, 600.0);
    options.area_margin_m = 600.0;
    options.min_site_spacing_m = 250.0;
    options.path_loss_exponent_mean = kExponent;
    options.shadowing_sigma_db = kSigmaDb;
    options.quantization_step_db = 2.0;
    options.saturation_dbm = -51.0;
    options.max_cells_per_report = 6;
    const EnuFrame frame(Geodetic{31.29, 121.21, 0.0});
    out->layout = MakeCellLayout(options, frame, 7);
    const RadioSimulator simulator(out->layout.cells, std::make_shared<LogDistanceModel>(), options,
                                   11);
    Random random(13);
    for (int track = 0; track < 40; ++track) {
      const Eigen::Vector2d start(random.Uniform(-600.0, 600.0), random.Uniform(-600.0, 600.0));
      const double heading = random.Uniform(0.0, 2.0 * M_PI);
      const Eigen::Vector2d step = 10.0 * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      for (int i = 0; i < 60; ++i) {
        Eigen::Vector2d position = start + i * step;
        // Fold the track back into the square, as streets turn.
        for (int axis = 0; axis < 2; ++axis) {
          double& value = position[axis];
          while (value > 600.0 || value < -600.0)
            value = value > 600.0 ? 1200.0 - value : -1200.0 - value;
        }
        const std::string id = std::to_string(track) + "-" + std::to_string(i);
        Report report = simulator.MakeReport(id, position, random);
        if (report.cells.empty()) continue;
        report.track_id = std::to_string(track);
        out->reports.push_back(report);
        TruthRecord truth;
        truth.report_id = id;
        truth.position = frame.ToGeodetic(Eigen::Vector3d(position.x(), position.y(), 0.0));
        truth.position.alt_m = 0.0;
        out->truth.push_back(truth);
      }
    }
    return out;
  }();
  return *test;
}

TEST(NormalTailTest, LogCdfAndMillsRatioAreAccurateAndContinuous) {
  for (double w : {-5.0, -1.0, 0.0, 1.0, 3.0}) {
    const double cdf = 0.5 * std::erfc(-w / std::sqrt(2.0));
    EXPECT_NEAR(LogNormalCdf(w), std::log(cdf), 1e-12) << w;
    EXPECT_NEAR(InverseMillsRatio(w), std::exp(-0.5 * w * w) / std::sqrt(2.0 * M_PI) / cdf,
                1e-10 * (1.0 + std::abs(w)))
        << w;
  }
  // The series takes over at -8: both sides agree to 1e-4 relative (its
  // next term is 15 / w^6 = 6e-5), and the tail stays finite far out.
  EXPECT_NEAR(LogNormalCdf(-8.0 - 1e-9) / LogNormalCdf(-8.0 + 1e-9), 1.0, 1e-5);
  EXPECT_NEAR(InverseMillsRatio(-8.0 - 1e-9) / InverseMillsRatio(-8.0 + 1e-9), 1.0, 1e-4);
  EXPECT_TRUE(std::isfinite(LogNormalCdf(-200.0)));
  EXPECT_NEAR(InverseMillsRatio(-200.0), 200.0, 0.01);
}

TEST(TrackFoldTest, IntegerIdsFoldByModuloAndTextIdsByAStableHash) {
  EXPECT_EQ(TrackFold("12", 5), 2);
  EXPECT_EQ(TrackFold("0", 5), 0);
  EXPECT_EQ(TrackFold("", 5), 0);
  const int fold = TrackFold("campus-walk", 5);
  EXPECT_GE(fold, 0);
  EXPECT_LT(fold, 5);
  EXPECT_EQ(TrackFold("campus-walk", 5), fold);
}

TEST(RadioTrainingTest, FindsTheSaturationTheFloorAndTheListLength) {
  const DriveTest& test = SimulatedDriveTest();
  const RadioSetup setup(test.layout.records, RadioModelSpec(), "cells");
  const TrainingSet set = MakeTrainingSet(setup, test.reports, test.truth, "reports");
  EXPECT_EQ(set.reports.size(), test.reports.size());
  EXPECT_EQ(set.max_reported, 6);
  ASSERT_TRUE(set.saturation_dbm.has_value());
  // Levels are -110 + 2k: the highest at or below -51 is -52.
  EXPECT_EQ(*set.saturation_dbm, -52.0);
  EXPECT_GE(set.floor_dbm, -110.0);
  EXPECT_EQ(set.level_step_db, 2.0);
  const TrainingSet held = SelectFold(set, 1, 5, true);
  const TrainingSet rest = SelectFold(set, 1, 5, false);
  EXPECT_EQ(held.reports.size() + rest.reports.size(), set.reports.size());
  for (const TrainingReport& report : held.reports) EXPECT_EQ(TrackFold(report.track_id, 5), 1);
  EXPECT_THROW(MakeTrainingSet(setup, test.reports, {}, "reports.csv"), InputError);
}

TEST(RadioCalibrationTest, CensoringRemovesTheBiasOfAHeardOnlyFit) {
  const DriveTest& test = SimulatedDriveTest();
  const RadioSetup setup(test.layout.records, RadioModelSpec(), "cells");
  const TrainingSet set = MakeTrainingSet(setup, test.reports, test.truth, "reports");
  CalibrationOptions heard_only;
  heard_only.censoring = false;
  heard_only.per_cell = false;
  CalibrationFit heard;
  FitLogDistance(setup, set, heard_only, "reports", &heard);
  CalibrationFit censored;
  const RadioModelSpec spec =
      FitLogDistance(setup, set, CalibrationOptions(), "reports", &censored);
  std::printf(
      "heard-only pooled: n %.2f sigma %.2f; censored per cell: n %.2f sigma %.2f rho %.2f "
      "missing %.2f (%lld unheard links, %d cells)\n",
      heard.path_loss_exponent, heard.shadowing_sigma_db, censored.path_loss_exponent,
      censored.shadowing_sigma_db, censored.shadowing_correlation, censored.missing_share,
      static_cast<long long>(censored.unheard_links), censored.cells_fitted);
  // The simulator's n is 3.5 +- 0.2 per cell and sigma 6 dB (plus the
  // 0.6 dB of 2 dB steps). A fit of the heard powers alone is too shallow:
  // far cells are listed only when their shadowing is high.
  EXPECT_LT(heard.path_loss_exponent, kExponent - 0.5);
  EXPECT_NEAR(censored.path_loss_exponent, kExponent, 0.25);
  EXPECT_NEAR(censored.shadowing_sigma_db, kSigmaDb, 0.75);
  EXPECT_GT(censored.unheard_links, 0);
  EXPECT_GT(censored.saturated_links, 0);
  EXPECT_EQ(censored.cells_fitted, 20);
  EXPECT_EQ(spec.cells.size(), 20u);
  // Every unheard cell is explained by its power here: none is missing
  // regardless.
  EXPECT_LT(censored.missing_share, 0.1);
}

struct Placed {
  std::vector<double> errors;
  int covered = 0;
};

// Trains on the tracks outside `fold` and places the fold's reports with
// each of `methods`.
std::vector<Placed> PlaceHeldOutTracks(const std::vector<RadioMethod>& methods, int fold) {
  const DriveTest& test = SimulatedDriveTest();
  const RadioSetup raw(test.layout.records, RadioModelSpec(), "cells");
  const TrainingSet all = MakeTrainingSet(raw, test.reports, test.truth, "reports");
  const TrainingSet training = SelectFold(all, fold, 5, false);
  const TrainingSet held = SelectFold(all, fold, 5, true);
  const RadioModelSpec spec = FitLogDistance(raw, training, CalibrationOptions(), "reports");
  const RadioSetup setup(test.layout.records, spec, "cells", raw.frame().origin());
  const FingerprintTrainingOptions options;
  auto model = std::make_shared<FingerprintModel>(TrainFingerprint(setup, training, options));
  model->Bind(setup);
  std::vector<Placed> out;
  for (const RadioMethod method : methods) {
    const auto estimator = MakeAnyRadioEstimator(method, options.estimator, model);
    Placed placed;
    for (const TrainingReport& report : held.reports) {
      RadioObservation observation;
      for (const auto& [cell, rss_dbm] : report.heard) {
        observation.links.push_back({&setup.cells()[cell], rss_dbm});
      }
      const RadioFix fix = estimator->Estimate(observation, setup.context());
      EXPECT_NE(fix.status, RadioStatus::kFailed) << fix.reason;
      const double error = (fix.position_in_enu - report.position_in_enu).norm();
      placed.errors.push_back(error);
      placed.covered += error <= fix.radius_m ? 1 : 0;
    }
    out.push_back(std::move(placed));
  }
  return out;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

TEST(FingerprintEstimatorTest, BeatsTheModelAndTheBaselinesOnHeldOutTracks) {
  const std::vector<Placed> placed =
      PlaceHeldOutTracks({RadioMethod::kFingerprint, RadioMethod::kNearestNeighbours,
                          RadioMethod::kMaximumLikelihood, RadioMethod::kCentroid},
                         0);
  const Placed& fingerprint = placed[0];
  const Placed& knn = placed[1];
  const Placed& ml = placed[2];
  const Placed& centroid = placed[3];
  const double n = static_cast<double>(fingerprint.errors.size());
  std::printf(
      "held-out reports %zu: median fingerprint %.1f m (coverage %.3f), knn %.1f m "
      "(%.3f), ml %.1f m, centroid %.1f m\n",
      fingerprint.errors.size(), Median(fingerprint.errors), fingerprint.covered / n,
      Median(knn.errors), knn.covered / n, Median(ml.errors), Median(centroid.errors));
  ASSERT_GT(fingerprint.errors.size(), 200u);
  EXPECT_LT(Median(fingerprint.errors), Median(ml.errors));
  EXPECT_LT(Median(fingerprint.errors), Median(knn.errors));
  EXPECT_LT(Median(fingerprint.errors), Median(centroid.errors));
  // The radii are calibrated on other tracks for 95%: within the binomial
  // spread of a few hundred reports and the difference between tracks.
  EXPECT_GT(fingerprint.covered / n, 0.85);
  EXPECT_LT(fingerprint.covered / n, 0.995);
  EXPECT_GT(knn.covered / n, 0.85);
}

TEST(FingerprintModelTest, FileRoundTripsAndRefusesCorruption) {
  const DriveTest& test = SimulatedDriveTest();
  const RadioSetup setup(test.layout.records, RadioModelSpec(), "cells");
  const TrainingSet set = MakeTrainingSet(setup, test.reports, test.truth, "reports");
  FingerprintOptions options;
  options.step_m = 20.0;
  options.bandwidth_m = 20.0;
  FingerprintModel model = FingerprintModel::Train(setup, set, options);
  model.mutable_meta().temperature = 0.4;
  const std::string bytes = model.Serialize();
  FingerprintModel read = FingerprintModel::Deserialize(bytes, "fp.bin");
  EXPECT_EQ(read.Serialize(), bytes);
  model.Bind(setup);
  read.Bind(setup);
  RadioObservation observation = setup.Observe(test.reports[100]);
  FingerprintModel::ReportLikelihood a(model, observation);
  FingerprintModel::ReportLikelihood b(read, observation);
  for (const Eigen::Vector2d& x :
       {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(123.4, -56.7), Eigen::Vector2d(5000.0, 0.0)}) {
    EXPECT_EQ(a.LogLikelihood(x), b.LogLikelihood(x));
  }
  // The likelihood peaks near the truth: the report's own position beats
  // one 500 m away.
  const Eigen::Vector2d truth = set.reports[100].position_in_enu;
  EXPECT_GT(a.RawLogLikelihood(truth), a.RawLogLikelihood(truth + Eigen::Vector2d(500.0, 0.0)));

  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  ExpectFileError([&] { FingerprintModel::Deserialize(flipped, "fp.bin"); }, "crc32",
                  "checksum mismatch");
  ExpectFileError(
      [&] { FingerprintModel::Deserialize(bytes.substr(0, bytes.size() - 3), "fp.bin"); }, "tag",
      "truncated");
  std::string wrong = bytes;
  wrong[0] = 'X';
  ExpectFileError([&] { FingerprintModel::Deserialize(wrong, "fp.bin"); }, "magic",
                  "not a fingerprint file");
  // A newer format: refused by version, not by checksum.
  std::string newer = bytes.substr(0, bytes.size() - 8);
  newer[8] = 2;
  const uint32_t crc = Crc32(newer);
  newer += "CRC3";
  for (int i = 0; i < 4; ++i) newer.push_back(static_cast<char>((crc >> (8 * i)) & 0xff));
  ExpectFileError([&] { FingerprintModel::Deserialize(newer, "fp.bin"); }, "version_major",
                  "format version 2");

  // A setup in another frame cannot use the model.
  const RadioSetup elsewhere(test.layout.records, RadioModelSpec(), "cells",
                             Geodetic{31.0, 121.0, 0.0});
  EXPECT_THROW(model.Bind(elsewhere), std::invalid_argument);
}

TEST(FingerprintModelTest, OccupancyIsADensityOverTheGridPeakingOnTheTrainingTracks) {
  const DriveTest& test = SimulatedDriveTest();
  const RadioSetup setup(test.layout.records, RadioModelSpec(), "cells");
  const TrainingSet set = MakeTrainingSet(setup, test.reports, test.truth, "reports");
  const FingerprintModel model = FingerprintModel::Train(setup, set, FingerprintOptions());
  const EnuBox extent = model.Extent();
  const double flat = std::log(0.1 / extent.Area());
  // Integrated on a 2.5 m lattice (a quarter of the grid step: the bilinear
  // field is integrated exactly up to the lattice's edge effects).
  const double step = 2.5;
  double mass = 0.0;
  for (double y = extent.min.y() + step / 2; y < extent.max.y(); y += step) {
    for (double x = extent.min.x() + step / 2; x < extent.max.x(); x += step) {
      mass += std::exp(model.LogOccupancy({x, y}, 0.1)) * step * step;
    }
  }
  EXPECT_NEAR(mass, 1.0, 0.01);
  // On a track far above the flat share; in the margin, 300 m from any
  // track, and off the grid, the flat share alone.
  EXPECT_GT(model.LogOccupancy(set.reports[250].position_in_enu, 0.1), flat + 2.0);
  EXPECT_DOUBLE_EQ(model.LogOccupancy(extent.min + Eigen::Vector2d(20.0, 20.0), 0.1), flat);
  EXPECT_DOUBLE_EQ(model.LogOccupancy(extent.min - Eigen::Vector2d(5.0, 5.0), 0.1), flat);
  // A flat share of 1: flat everywhere.
  EXPECT_DOUBLE_EQ(model.LogOccupancy(set.reports[250].position_in_enu, 1.0),
                   -std::log(extent.Area()));
  // Read from its file, unbound: the same prior.
  const FingerprintModel read = FingerprintModel::Deserialize(model.Serialize(), "fp.bin");
  EXPECT_DOUBLE_EQ(read.LogOccupancy(set.reports[250].position_in_enu, 0.1),
                   model.LogOccupancy(set.reports[250].position_in_enu, 0.1));
}

TEST(FingerprintModelTest, NearestNeighbourOfATrainingReportIsItsOwnPosition) {
  const DriveTest& test = SimulatedDriveTest();
  const RadioSetup setup(test.layout.records, RadioModelSpec(), "cells");
  const TrainingSet set = MakeTrainingSet(setup, test.reports, test.truth, "reports");
  FingerprintOptions options;
  options.neighbours = 1;
  auto model = std::make_shared<FingerprintModel>(FingerprintModel::Train(setup, set, options));
  model->Bind(setup);
  const auto knn =
      MakeFingerprintEstimator(RadioMethod::kNearestNeighbours, RadioEstimatorOptions(), model);
  const RadioFix fix = knn->Estimate(setup.Observe(test.reports[250]), setup.context());
  EXPECT_EQ(fix.status, RadioStatus::kOk);
  EXPECT_LT((fix.position_in_enu - set.reports[250].position_in_enu).norm(), 1e-6);
  EXPECT_THROW(MakeRadioEstimator(RadioMethod::kFingerprint, RadioEstimatorOptions()), ConfigError);
}

}  // namespace
}  // namespace bimodal
