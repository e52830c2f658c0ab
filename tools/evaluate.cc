// evaluate: scores localization results against ground truth: per method, the
// number of reports, how many were placed, coarse or failed, the median, 67th
// and 95th percentile and RMS horizontal error, the median reported radius, and
// the coverage (the share of placed reports whose error is at most their
// reported radius, which should be near the radius's 95%).
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_set>
#include <vector>

#include <nlohmann/json.hpp>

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
      "evaluate: scores localization results (JSON Lines, one per report; every entry of "
      "\"estimates\" when present) against a truth CSV (report_id, lat, lon) and prints, per "
      "method: n, placed, coarse, failed, median / 67th / 95th percentile and RMS error (m), "
      "median reported radius (m) and coverage (share of placed reports with error <= radius). "
      "Percentiles interpolate linearly between order statistics.",
      "evaluate"};
  CommonFlags flags;
  AddCommonFlags(app, "evaluate", flags);
  std::string results;
  std::string truth_path;
  std::string method = "result";
  bool json = false;
  bool shots_only = false;
  std::string per_report;
  app.add_option("--results", results, "Result file (JSON Lines)")->required();
  app.add_option("--truth", truth_path, "Truth CSV: report_id, lat, lon")->required();
  app.add_option("--method", method,
                 "Name for results without an \"estimates\" array (e.g. fused results)")
      ->capture_default_str();
  app.add_flag("--shots-only", shots_only,
               "Score only the results that carry an \"image\" (the reports sent with a shot)");
  app.add_option("--per-report", per_report,
                 "Also write every scored estimate as CSV (report_id, method, status, error_m, "
                 "accuracy_m; written atomically)");
  app.add_flag("--json", json,
               "Print JSON instead of a table (adds mean_iterations: the mean of the fixes' "
               "\"iterations\", null when none states it)");
  if (const auto done = ParseCommandLine(app, argc, argv)) return *done;
  return RunCommand("evaluate", [&]() {
    flags.Apply();
    const std::vector<TruthRecord> truth = ReadTruthFile(truth_path);
    int64_t without_truth = 0;
    const std::vector<ScoredEstimate> estimates =
        ScoreResults(results, truth, method, &without_truth, shots_only);
    if (without_truth > 0) {
      LogWarning() << without_truth << " results have no truth (report_id not in " << truth_path
                   << ")";
    }
    if (!per_report.empty()) {
      std::ostringstream csv;
      csv << "report_id,method,status,error_m,accuracy_m\n" << std::setprecision(10);
      for (const ScoredEstimate& e : estimates) {
        csv << e.report_id << "," << e.method << "," << e.status << ",";
        if (e.status != "failed")
          csv << e.error_m << "," << e.accuracy_m;
        else
          csv << ",";
        csv << "\n";
      }
      WriteFileAtomically(per_report, csv.str());
    }
    std::unordered_set<std::string> scored;
    for (const ScoredEstimate& estimate : estimates) scored.insert(estimate.report_id);
    // With --shots-only the truth's other reports are expected to go unscored.
    const size_t missing = shots_only ? 0 : truth.size() - scored.size();
    if (missing > 0) LogInfo() << missing << " reports of the truth have no result";
    const auto summaries = SummarizeByMethod(estimates);
    if (!json) {
      std::cout << SummaryTable(summaries);
      return static_cast<int>(kExitSuccess);
    }
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const auto& [name, s] : summaries) {
      out.push_back(SummaryJson(
          name, s,
          shots_only ? std::nullopt : std::optional<int64_t>(static_cast<int64_t>(missing))));
    }
    std::cout << out.dump(2) << "\n";
    return static_cast<int>(kExitSuccess);
  });
}

}  // namespace
}  // namespace bimodal

int main(int argc, char** argv) { return bimodal::Main(argc, argv); }
