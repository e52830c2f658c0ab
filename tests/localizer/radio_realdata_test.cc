// The radio estimators on the real Jiading GSM reports, with a log-distance
// model fitted crudely (pooled, in-sample, no censoring): every estimator's
// error percentiles and coverage beside the two baselines, from one run. The
// data's README measured an RSS-weighted centroid at about 670 m median and
// warns that a path-loss model ranges poorly there (about -7 dB per decade,
// sigma about 9 dB); these bounds are that README's, widened, not tuned.
#include <chrono>
#include <cstdio>
#include <map>
#include <unordered_map>

#include <gtest/gtest.h>

#include "localizer/inputs.h"
#include "localizer/radio_calibrate.h"
#include "localizer/radio_localize.h"
#include "shared/tables/truth.h"
#include "tests/helpers/test_data.h"
#include "tools/eval/metrics.h"

namespace bimodal {
namespace {

TEST(RadioRealdataTest, JiadingWithAPooledLogDistanceFit) {
  BIMODAL_REQUIRE_DATA("radio/jiading/nmr.csv");
  LocalizerInputOptions options;
  options.cells_path = testing::DataPath("radio/jiading/cells.csv");
  options.reports_path = testing::DataPath("radio/jiading/nmr.csv");
  options.reports.duplicate_cells = DuplicateCells::kKeepFirst;
  const LocalizerInputs inputs = LoadLocalizerInputs(options);
  const std::vector<TruthRecord> truth =
      ReadTruthFile(testing::DataPath("radio/jiading/truth.csv"));
  const RadioSetup fit_setup(inputs.cells, RadioModelSpec(), options.cells_path);
  const RadioModelSpec spec =
      FitLogDistancePooled(fit_setup, inputs.reports, truth, options.reports_path);
  std::printf("pooled fit: P0 %.1f dBm at 1 m, n %.2f, sigma %.1f dB, rho %.2f\n",
              spec.log_distance.ref_power_dbm, spec.log_distance.path_loss_exponent,
              spec.log_distance.shadowing_sigma_db, spec.shadowing_correlation);
  EXPECT_GT(spec.log_distance.path_loss_exponent, 0.4);
  EXPECT_LT(spec.log_distance.path_loss_exponent, 1.5);
  EXPECT_GT(spec.log_distance.shadowing_sigma_db, 7.0);
  EXPECT_LT(spec.log_distance.shadowing_sigma_db, 13.0);

  const RadioSetup setup(inputs.cells, spec, options.cells_path);
  std::unordered_map<std::string, const TruthRecord*> truth_by_id;
  for (const TruthRecord& record : truth) truth_by_id[record.report_id] = &record;
  const std::vector<RadioMethod> methods = {RadioMethod::kMaximumLikelihood,
                                            RadioMethod::kLeastSquares, RadioMethod::kCircles,
                                            RadioMethod::kStrongestCell, RadioMethod::kCentroid};
  std::map<RadioMethod, std::vector<ScoredEstimate>> scored;
  std::map<RadioMethod, double> seconds;
  // Every 4th report: 2,754 of them, a few seconds per method.
  for (size_t r = 0; r < inputs.reports.size(); r += 4) {
    const Report& report = inputs.reports[r];
    const auto found = truth_by_id.find(report.report_id);
    ASSERT_NE(found, truth_by_id.end()) << report.report_id;
    Geodetic ground = found->second->position;
    ground.alt_m = 0.0;
    const Eigen::Vector2d position = setup.frame().ToEnu(ground).head<2>();
    const RadioObservation observation = setup.Observe(report);
    for (RadioMethod method : methods) {
      const auto start = std::chrono::steady_clock::now();
      const RadioFix fix = MakeRadioEstimator(method, RadioEstimatorOptions())
                               ->Estimate(observation, setup.context());
      seconds[method] +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ASSERT_NE(fix.status, RadioStatus::kFailed) << report.report_id << ": " << fix.reason;
      ASSERT_TRUE(fix.position_in_enu.allFinite()) << report.report_id;
      ASSERT_TRUE(std::isfinite(fix.radius_m) && fix.radius_m > 0.0) << report.report_id;
      // A point fix knows more than its search area (at most 2 x 35 km wide).
      if (fix.status == RadioStatus::kOk) {
        EXPECT_LT(fix.radius_m, 2.0 * std::sqrt(2.0) * RadioEstimatorOptions().max_range_m)
            << RadioMethodName(method) << " " << report.report_id;
      }
      ScoredEstimate estimate;
      estimate.report_id = report.report_id;
      estimate.method = std::string(RadioMethodName(method));
      estimate.status = std::string(RadioStatusName(fix.status));
      estimate.error_m = (fix.position_in_enu - position).norm();
      estimate.accuracy_m = fix.radius_m;
      scored[method].push_back(estimate);
    }
  }
  std::vector<std::pair<std::string, ErrorSummary>> summaries;
  for (RadioMethod method : methods) {
    summaries.emplace_back(std::string(RadioMethodName(method)), Summarize(scored[method]));
  }
  std::printf("%s", SummaryTable(summaries).c_str());
  for (RadioMethod method : methods) {
    std::printf("%-9s %.2f ms per report\n", std::string(RadioMethodName(method)).c_str(),
                1e3 * seconds[method] / static_cast<double>(scored[method].size()));
  }
  const ErrorSummary& centroid = summaries.back().second;
  EXPECT_GT(centroid.median_m, 500.0);
  EXPECT_LT(centroid.median_m, 850.0);
}

}  // namespace
}  // namespace bimodal
