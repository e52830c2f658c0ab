#include "tools/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "shared/geodesy/geodesy.h"
#include "shared/util/error.h"

namespace bimodal {
namespace {

using Json = nlohmann::json;

double Number(const Json& object, const char* key, const std::string& path, int64_t line,
              const std::string& field) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) {
    throw InputError(path, line, field + key, "missing or not a number");
  }
  const double value = it->get<double>();
  if (!std::isfinite(value)) throw InputError(path, line, field + key, "not finite");
  return value;
}

// One fix object (top level or an element of "estimates").
ScoredEstimate ScoreFix(const Json& fix, const std::string& method, const TruthRecord& truth,
                        const std::string& path, int64_t line, const std::string& field) {
  ScoredEstimate estimate;
  estimate.report_id = truth.report_id;
  estimate.method = method;
  estimate.line = line;
  const auto status = fix.find("status");
  estimate.status = status != fix.end() && status->is_string() ? status->get<std::string>() : "ok";
  const auto location = fix.find("location");
  if (estimate.status == "failed" || location == fix.end()) {
    estimate.status = "failed";
    return estimate;
  }
  if (!location->is_object()) throw InputError(path, line, field + "location", "not an object");
  Geodetic position;
  position.lat_deg = Number(*location, "lat", path, line, field + "location.");
  position.lon_deg = Number(*location, "lng", path, line, field + "location.");
  CheckGeodetic(position, path, line);
  estimate.accuracy_m = Number(fix, "accuracy", path, line, field);
  if (fix.contains("iterations")) {
    estimate.iterations = static_cast<int>(Number(fix, "iterations", path, line, field));
  }
  const EnuFrame frame(truth.position);
  estimate.error_m = frame.ToEnu(position).head<2>().norm();
  return estimate;
}

}  // namespace

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (position - static_cast<double>(below)) * (values[above] - values[below]);
}

ErrorSummary Summarize(const std::vector<ScoredEstimate>& estimates) {
  ErrorSummary summary;
  std::vector<double> errors;
  std::vector<double> radii;
  double squares = 0.0;
  int64_t covered = 0;
  double iterations = 0.0;
  int64_t with_iterations = 0;
  for (const ScoredEstimate& estimate : estimates) {
    ++summary.reports;
    if (estimate.status == "failed") {
      ++summary.failed;
      continue;
    }
    if (estimate.status == "coarse") ++summary.coarse;
    errors.push_back(estimate.error_m);
    squares += estimate.error_m * estimate.error_m;
    radii.push_back(estimate.accuracy_m);
    if (estimate.error_m <= estimate.accuracy_m) ++covered;
    if (estimate.iterations >= 0) {
      iterations += estimate.iterations;
      ++with_iterations;
    }
  }
  summary.placed = static_cast<int64_t>(errors.size());
  if (summary.placed == 0) return summary;
  const double placed = static_cast<double>(summary.placed);
  summary.median_m = Quantile(errors, 0.5);
  summary.p67_m = Quantile(errors, 0.67);
  summary.p95_m = Quantile(errors, 0.95);
  summary.rmse_m = std::sqrt(squares / placed);
  summary.median_accuracy_m = Quantile(radii, 0.5);
  summary.coverage = static_cast<double>(covered) / placed;
  summary.mean_iterations =
      with_iterations > 0 ? iterations / static_cast<double>(with_iterations) : NAN;
  return summary;
}

std::vector<ScoredEstimate> ScoreResults(const std::string& results_path,
                                         const std::vector<TruthRecord>& truth,
                                         const std::string& default_method, int64_t* without_truth,
                                         bool shots_only) {
  std::unordered_map<std::string, const TruthRecord*> truth_by_id;
  for (const TruthRecord& record : truth) truth_by_id[record.report_id] = &record;
  std::ifstream in(results_path);
  if (!in) throw IoError(results_path, "cannot open");
  std::vector<ScoredEstimate> estimates;
  std::unordered_map<std::string, int64_t> seen;  // report_id -> first line
  int64_t skipped = 0;
  std::string text;
  for (int64_t line = 1; std::getline(in, text); ++line) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    Json result;
    try {
      result = Json::parse(text);
    } catch (const Json::exception& error) {  // parse_error, or out_of_range for 1e999
      throw InputError(results_path, line, "", std::string("not valid JSON: ") + error.what());
    }
    const auto id = result.find("report_id");
    if (!result.is_object() || id == result.end() || !id->is_string()) {
      throw InputError(results_path, line, "report_id", "missing or not a string");
    }
    const auto [first, inserted] = seen.emplace(id->get<std::string>(), line);
    if (!inserted) {
      throw InputError(results_path, line, "report_id",
                       "report '" + first->first + "' has a result on line " +
                           std::to_string(first->second) + " already");
    }
    if (shots_only && !result.contains("image")) continue;
    const auto found = truth_by_id.find(id->get<std::string>());
    if (found == truth_by_id.end()) {
      ++skipped;
      continue;
    }
    const auto list = result.find("estimates");
    if (list == result.end()) {
      estimates.push_back(ScoreFix(result, default_method, *found->second, results_path, line, ""));
      continue;
    }
    if (!list->is_array()) throw InputError(results_path, line, "estimates", "not an array");
    for (size_t i = 0; i < list->size(); ++i) {
      const Json& fix = (*list)[i];
      const std::string field = "estimates[" + std::to_string(i) + "].";
      const auto method = fix.find("method");
      if (!fix.is_object() || method == fix.end() || !method->is_string()) {
        throw InputError(results_path, line, field + "method", "missing or not a string");
      }
      estimates.push_back(
          ScoreFix(fix, method->get<std::string>(), *found->second, results_path, line, field));
    }
  }
  if (in.bad()) throw IoError(results_path, "read failed");
  if (without_truth != nullptr) *without_truth = skipped;
  return estimates;
}

std::vector<std::pair<std::string, ErrorSummary>> SummarizeByMethod(
    const std::vector<ScoredEstimate>& estimates) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<ScoredEstimate>> by_method;
  for (const ScoredEstimate& estimate : estimates) {
    auto& list = by_method[estimate.method];
    if (list.empty()) order.push_back(estimate.method);
    list.push_back(estimate);
  }
  std::vector<std::pair<std::string, ErrorSummary>> summaries;
  for (const std::string& method : order) {
    summaries.emplace_back(method, Summarize(by_method[method]));
  }
  return summaries;
}

nlohmann::ordered_json SummaryJson(const std::string& method, const ErrorSummary& summary,
                                   std::optional<int64_t> truth_without_result) {
  const bool placed = summary.placed > 0;
  const auto statistic = [placed](double value) {
    return placed && std::isfinite(value) ? nlohmann::ordered_json(value)
                                          : nlohmann::ordered_json();
  };
  nlohmann::ordered_json row = {{"method", method},
                                {"n", summary.reports},
                                {"placed", summary.placed},
                                {"coarse", summary.coarse},
                                {"failed", summary.failed}};
  row["median_m"] = statistic(summary.median_m);
  row["p67_m"] = statistic(summary.p67_m);
  row["p95_m"] = statistic(summary.p95_m);
  row["rmse_m"] = statistic(summary.rmse_m);
  row["median_accuracy_m"] = statistic(summary.median_accuracy_m);
  row["coverage"] = statistic(summary.coverage);
  row["mean_iterations"] = statistic(summary.mean_iterations);
  row["truth_without_result"] = truth_without_result ? nlohmann::ordered_json(*truth_without_result)
                                                     : nlohmann::ordered_json();
  return row;
}

std::string SummaryTable(const std::vector<std::pair<std::string, ErrorSummary>>& summaries) {
  std::string out;
  char row[256];
  std::snprintf(row, sizeof(row), "%-10s %7s %7s %7s %7s %10s %10s %10s %10s %10s %8s\n", "method",
                "n", "placed", "coarse", "failed", "median_m", "p67_m", "p95_m", "rmse_m",
                "radius_m", "coverage");
  out += row;
  for (const auto& [method, s] : summaries) {
    std::snprintf(row, sizeof(row), "%-10s %7lld %7lld %7lld %7lld", method.c_str(),
                  static_cast<long long>(s.reports), static_cast<long long>(s.placed),
                  static_cast<long long>(s.coarse), static_cast<long long>(s.failed));
    out += row;
    if (s.placed == 0) {  // no statistics: not zeros, which would read as perfect
      std::snprintf(row, sizeof(row), " %10s %10s %10s %10s %10s %8s\n", "-", "-", "-", "-", "-",
                    "-");
    } else {
      std::snprintf(row, sizeof(row), " %10.1f %10.1f %10.1f %10.1f %10.1f %8.3f\n", s.median_m,
                    s.p67_m, s.p95_m, s.rmse_m, s.median_accuracy_m, s.coverage);
    }
    out += row;
  }
  return out;
}

}  // namespace bimodal
