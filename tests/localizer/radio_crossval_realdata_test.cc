// Grouped cross-validation of the radio estimators on the real Jiading GSM
// drive test (issue 9), on every 8th test report of each fold to stay
// within a couple of minutes: the fingerprint learned from other tracks
// beats nearest-neighbour fingerprinting, the calibrated path-loss
// estimators and the baselines, and its radius holds the truth about as
// often as it says. The target (80 m median) is reported by the
// full run of `crossval` in the closing note, not asserted here.
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "localizer/inputs.h"
#include "shared/util/file.h"
#include "tests/helpers/temp_dir.h"
#include "tests/helpers/test_data.h"
#include "tools/eval/metrics.h"
#include "tools/eval/radio_crossval.h"

namespace bimodal {
namespace {

struct Jiading {
  std::string cells_path = testing::DataPath("radio/jiading/cells.csv");
  std::string reports_path = testing::DataPath("radio/jiading/nmr.csv");
  LocalizerInputs inputs;
  std::vector<TruthRecord> truth;
};

// The drive test as crossval reads it (NMR logs repeat the serving cell).
Jiading LoadJiading() {
  Jiading data;
  LocalizerInputOptions inputs;
  inputs.cells_path = data.cells_path;
  inputs.reports_path = data.reports_path;
  inputs.reports.duplicate_cells = DuplicateCells::kKeepFirst;
  data.inputs = LoadLocalizerInputs(inputs);
  data.truth = ReadTruthFile(testing::DataPath("radio/jiading/truth.csv"));
  return data;
}

// The results scored by method against the truth; the table printed.
std::map<std::string, ErrorSummary> Score(const CrossValidationResult& result,
                                          const std::vector<TruthRecord>& truth) {
  testing::TempDir dir;
  WriteFileAtomically(dir.File("results.jsonl"), result.results_jsonl);
  const auto summaries = SummarizeByMethod(ScoreResults(dir.File("results.jsonl"), truth, "x"));
  std::printf("%s", SummaryTable(summaries).c_str());
  return {summaries.begin(), summaries.end()};
}

TEST(RadioCrossvalRealdataTest, JiadingFingerprintBeatsEveryOtherEstimator) {
  BIMODAL_REQUIRE_DATA("radio/jiading/nmr.csv");
  const Jiading data = LoadJiading();
  CrossValidationOptions options;
  options.test_every = 8;
  const CrossValidationResult result =
      CrossValidateRadio(data.inputs.cells, data.cells_path, data.inputs.reports, data.truth,
                         data.reports_path, options);
  // Tracks never split: the folds' test tracks and training tracks differ
  // (track_id mod 5; the data holds no track of fold 2).
  EXPECT_GE(result.folds.size(), 4u);
  for (const FoldReport& fold : result.folds) {
    EXPECT_GT(fold.training_reports, 5000);
    EXPECT_GT(fold.test_reports, 100);
    EXPECT_GT(fold.temperature, 0.0);
    EXPECT_LE(fold.temperature, 1.0);
    // Censoring steepens the heard-only fit (README: about 0.7 pooled).
    EXPECT_GT(fold.censored.path_loss_exponent, fold.heard_only.path_loss_exponent);
  }
  const std::map<std::string, ErrorSummary> by_method = Score(result, data.truth);
  ASSERT_EQ(by_method.size(), 7u);
  const ErrorSummary& fingerprint = by_method.at("fingerprint");
  EXPECT_EQ(fingerprint.failed, 0);
  for (const char* other : {"knn", "ml", "wnls", "circles", "strongest", "centroid"}) {
    EXPECT_LT(fingerprint.median_m, by_method.at(other).median_m) << other;
  }
  // README: an RSS-weighted centroid about 670 m, nearest neighbours about
  // 100 m; a fingerprint at a quarter of the centroid's error at most.
  EXPECT_LT(fingerprint.median_m, 0.25 * by_method.at("centroid").median_m);
  EXPECT_GE(fingerprint.coverage, 0.90);
  EXPECT_LE(fingerprint.coverage, 0.98);
}

// Tracking (issue 10): the fusion filter follows each test track of fold 0
// through all its reports on the fold's fingerprint, scored on every 8th
// report beside the single-report fingerprint on the same reports. It
// shortens the tail (a track does not jump where one report's likelihood
// would); the two-filter smoother, using the track's later reports too,
// comes nearer than both (fold 0: medians 49.0 m smoothed, 57.4 m filtered,
// 59.9 m single-report; 95th percentiles 289, 367 and 471 m). The issue's
// 50 m median and the coverage are reported by the full run of `crossval
// --track --smooth` in the closing note, not asserted here.
TEST(RadioCrossvalRealdataTest, JiadingTrackingShortensTheTail) {
  BIMODAL_REQUIRE_DATA("radio/jiading/nmr.csv");
  const Jiading data = LoadJiading();
  CrossValidationOptions options;
  options.test_every = 8;
  options.only_fold = 0;
  options.methods = {RadioMethod::kFingerprint};
  options.track = true;
  options.locate.smoothing = true;
  const CrossValidationResult result =
      CrossValidateRadio(data.inputs.cells, data.cells_path, data.inputs.reports, data.truth,
                         data.reports_path, options);
  ASSERT_EQ(result.folds.size(), 1u);
  const std::map<std::string, ErrorSummary> by_method = Score(result, data.truth);
  ASSERT_EQ(by_method.count("track"), 1u);
  const ErrorSummary& track = by_method.at("track");
  const ErrorSummary& fingerprint = by_method.at("fingerprint");
  EXPECT_EQ(track.reports, fingerprint.reports);
  EXPECT_EQ(track.failed, 0);
  EXPECT_LT(track.p95_m, fingerprint.p95_m);
  ASSERT_EQ(by_method.count("smoothed"), 1u);
  const ErrorSummary& smoothed = by_method.at("smoothed");
  EXPECT_EQ(smoothed.reports, fingerprint.reports);
  EXPECT_EQ(smoothed.failed, 0);
  EXPECT_LT(smoothed.median_m, track.median_m);
  EXPECT_LT(smoothed.median_m, fingerprint.median_m);
  EXPECT_LT(smoothed.p95_m, track.p95_m);
}

}  // namespace
}  // namespace bimodal
