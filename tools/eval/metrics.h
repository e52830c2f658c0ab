// Error statistics of positioning results against ground truth, as the
// evaluation commands print them: percentiles of the horizontal error and
// the coverage of the reported accuracy radius.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shared/tables/truth.h"

namespace bimodal {

// One estimate of one report, read from a result file.
struct ScoredEstimate {
  std::string report_id;
  std::string method;
  std::string status;       // "ok", "coarse" or "failed"
  double error_m = 0.0;     // horizontal, to the truth; unset when failed
  double accuracy_m = 0.0;  // the reported radius
  int iterations = -1;  // the fix's own "iterations" (filter steps, solver iterations); -1: none
  int64_t line = 0;     // in the result file
};

struct ErrorSummary {
  int64_t reports = 0;  // with a truth and a result
  int64_t placed = 0;   // status ok or coarse
  int64_t coarse = 0;
  int64_t failed = 0;
  // Over the placed reports; percentiles by linear interpolation between
  // order statistics (Hyndman and Fan type 7, numpy's default).
  double median_m = 0.0;
  double p67_m = 0.0;
  double p95_m = 0.0;
  double rmse_m = 0.0;
  double median_accuracy_m = 0.0;  // the reported radius
  // Share of the placed reports whose error is at most their accuracy.
  double coverage = 0.0;
  // Mean "iterations" over the placed estimates that state it; NaN when none
  // (also when nothing was placed).
  double mean_iterations = std::numeric_limits<double>::quiet_NaN();
};

// The q-quantile (0 <= q <= 1) of `values` (type 7); 0 for none.
double Quantile(std::vector<double> values, double q);

ErrorSummary Summarize(const std::vector<ScoredEstimate>& estimates);

// Reads JSON Lines results (FORMATS.md, "Localization result"; the radio
// command's "estimates" array, else the top-level fix under `default_method`)
// and scores each estimate against `truth` by report_id. Results without a
// truth are counted in `without_truth` and skipped; a report with two result
// lines is refused. With `shots_only`, only results that carry an "image"
// (a shot's report) are scored. Throws InputError naming the line and field, IoError if
// unreadable.
std::vector<ScoredEstimate> ScoreResults(const std::string& results_path,
                                         const std::vector<TruthRecord>& truth,
                                         const std::string& default_method,
                                         int64_t* without_truth = nullptr, bool shots_only = false);

// Summaries by method, in order of first appearance in the results.
std::vector<std::pair<std::string, ErrorSummary>> SummarizeByMethod(
    const std::vector<ScoredEstimate>& estimates);

// One summary as `evaluate --json` prints it: method, n, placed, coarse,
// failed, median_m, p67_m, p95_m, rmse_m, median_accuracy_m, coverage,
// mean_iterations, truth_without_result. A statistic is null when nothing was
// placed or when it is NaN (not defined for the method); truth_without_result
// is null when not given.
nlohmann::ordered_json SummaryJson(const std::string& method, const ErrorSummary& summary,
                                   std::optional<int64_t> truth_without_result);

// A fixed-width table of the summaries (one row per method; "-" for the
// statistics of a method that placed nothing).
std::string SummaryTable(const std::vector<std::pair<std::string, ErrorSummary>>& summaries);

}  // namespace bimodal
