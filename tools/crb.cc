// crb: the Cramer-Rao lower bound of radio positioning at each report's true
// position (localizer/radio_problem.h: (J^T Sigma^-1 J)^-1 for the heard
// cells' mean powers under the radio model, shadowing correlated by rho).
// Its square root of the trace is the RMS error no unbiased estimator using
// those powers can beat there. The bound ignores what the model's Gaussian
// leaves out: the cells not heard (censoring), 1 dB quantisation and
// saturation, and the prior of a bounded area; so an estimator that uses them
// (ml does) can come below it on a few reports.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "localizer/inputs.h"
#include "localizer/radio_localize.h"
#include "localizer/radio_problem.h"
#include "shared/radio/model_file.h"
#include "shared/tables/truth.h"
#include "shared/util/cli.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/log.h"
#include "tools/eval/metrics.h"

namespace bimodal {
namespace {

int Main(int argc, char** argv) {
  CLI::App app{
      "crb: the Cramer-Rao bound of radio positioning at each report's true position, "
      "sqrt(trace) in metres (the RMS error floor of an unbiased estimator from the heard "
      "cells' powers under the model; cells not heard, quantisation and saturation are not "
      "in it). Prints JSON in evaluate's form (method \"crb\"): n, placed = reports with a "
      "finite bound, failed = reports whose known cells leave a direction unobservable (none "
      "or one, or all on one line through the phone), and the median, 67th and 95th "
      "percentile and RMS of the finite bounds.",
      "crb"};
  CommonFlags flags;
  AddCommonFlags(app, "crb", flags);
  LocalizerInputOptions inputs;
  std::string model_path;
  std::string truth_path;
  std::string per_report;
  app.add_option("--cells", inputs.cells_path, "Cells CSV")->required();
  app.add_option("--reports", inputs.reports_path, "Measurement reports CSV")->required();
  app.add_option("--model", model_path, "Radio model file (JSON)")->required();
  app.add_option("--truth", truth_path, "Truth CSV: report_id, lat, lon")->required();
  app.add_option("--per-report", per_report,
                 "Also write report_id, cells (known and heard), bound_m as CSV (written "
                 "atomically; bound_m empty where unbounded)");
  if (const auto done = ParseCommandLine(app, argc, argv)) return *done;
  return RunCommand("crb", [&]() {
    flags.Apply();
    if (!per_report.empty()) CheckOutputFolder(per_report);
    const LocalizerInputs loaded = LoadLocalizerInputs(inputs);
    const RadioSetup setup(loaded.cells, ReadRadioModelFile(model_path), inputs.cells_path);
    std::unordered_map<std::string, const TruthRecord*> truth_by_id;
    const std::vector<TruthRecord> truth = ReadTruthFile(truth_path);
    for (const TruthRecord& record : truth) truth_by_id[record.report_id] = &record;
    std::vector<double> bounds;
    int64_t reports = 0;
    int64_t without_truth = 0;
    std::ostringstream csv;
    csv << "report_id,cells,bound_m\n" << std::setprecision(10);
    for (const Report& report : loaded.reports) {
      const auto found = truth_by_id.find(report.report_id);
      if (found == truth_by_id.end()) {
        ++without_truth;
        continue;
      }
      ++reports;
      const RadioObservation observation = setup.Observe(report);
      const Eigen::Vector2d position = setup.frame().ToEnu(found->second->position).head<2>();
      double bound_m = std::numeric_limits<double>::infinity();
      if (!observation.links.empty()) {
        const RssLikelihood likelihood(observation, setup.context());
        bound_m = std::sqrt(CramerRaoBound(likelihood, position).trace());
      }
      csv << report.report_id << "," << observation.links.size() << ",";
      if (std::isfinite(bound_m)) {
        bounds.push_back(bound_m);
        csv << bound_m;
      }
      csv << "\n";
    }
    if (without_truth > 0) {
      LogWarning() << without_truth << " reports have no truth (report_id not in " << truth_path
                   << ")";
    }
    if (!per_report.empty()) WriteFileAtomically(per_report, csv.str());
    // The bounds in evaluate's summary; no radius, so no coverage.
    ErrorSummary summary;
    summary.reports = reports;
    summary.placed = static_cast<int64_t>(bounds.size());
    summary.failed = reports - summary.placed;
    summary.median_m = Quantile(bounds, 0.5);
    summary.p67_m = Quantile(bounds, 0.67);
    summary.p95_m = Quantile(bounds, 0.95);
    double squares = 0.0;
    for (const double bound : bounds) squares += bound * bound;
    summary.rmse_m = std::sqrt(squares / static_cast<double>(std::max<size_t>(1, bounds.size())));
    summary.median_accuracy_m = std::numeric_limits<double>::quiet_NaN();
    summary.coverage = std::numeric_limits<double>::quiet_NaN();
    const nlohmann::ordered_json row = SummaryJson("crb", summary, std::nullopt);
    std::cout << nlohmann::ordered_json::array({row}).dump(2) << "\n";
    return static_cast<int>(kExitSuccess);
  });
}

}  // namespace
}  // namespace bimodal

int main(int argc, char** argv) { return bimodal::Main(argc, argv); }
