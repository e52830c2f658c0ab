#include "localizer/radio_calibrate.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "shared/util/error.h"
#include "shared/util/numbers.h"

namespace bimodal {

RadioModelSpec FitLogDistancePooled(const RadioSetup& setup, const std::vector<Report>& reports,
                                    const std::vector<TruthRecord>& truth,
                                    const std::string& reports_source, PooledFitStats* stats) {
  std::unordered_map<std::string, const TruthRecord*> truth_by_id;
  for (const TruthRecord& record : truth) truth_by_id[record.report_id] = &record;
  PooledFitStats counts;
  // Per link: x = 10 log10(d), y = rss; and each report's link range, for rho.
  std::vector<double> x;
  std::vector<double> y;
  std::vector<std::pair<size_t, size_t>> report_links;
  for (const Report& report : reports) {
    const auto found = truth_by_id.find(report.report_id);
    if (found == truth_by_id.end()) {
      ++counts.reports_without_truth;
      continue;
    }
    ++counts.reports;
    Geodetic ground = found->second->position;
    ground.alt_m = 0.0;
    const Eigen::Vector2d position = setup.frame().ToEnu(ground).head<2>();
    const RadioObservation observation = setup.Observe(report);
    counts.unknown_cells += static_cast<int64_t>(observation.unknown_cell_ids.size());
    const size_t first = x.size();
    for (const RadioLink& link : observation.links) {
      const double distance_m =
          std::max(LinkDistanceM(setup.context(), *link.cell, position), kMinRangeM);
      x.push_back(10.0 * std::log10(distance_m));
      y.push_back(link.rss_dbm);
    }
    report_links.emplace_back(first, x.size());
  }
  counts.links = static_cast<int64_t>(x.size());
  if (stats != nullptr) *stats = counts;
  if (x.size() < 10) {
    throw InputError(reports_source, 0, "report_id",
                     "only " + std::to_string(x.size()) +
                         " links have a truth and a known cell; a fit needs at least 10");
  }
  const double n = static_cast<double>(x.size());
  double mean_x = 0.0;
  double mean_y = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    mean_x += x[i] / n;
    mean_y += y[i] / n;
  }
  double sxx = 0.0;
  double sxy = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mean_x) * (x[i] - mean_x);
    sxy += (x[i] - mean_x) * (y[i] - mean_y);
  }
  if (!(sxx > 1e-6 * n)) {
    throw InputError(reports_source, 0, "report_id",
                     "every fitted link has the same distance: no slope to fit");
  }
  const double slope = sxy / sxx;  // dB per 10 log10(d): -n
  const double intercept = mean_y - slope * mean_x;
  std::vector<double> residuals(x.size());
  double squares = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    residuals[i] = y[i] - (intercept + slope * x[i]);
    squares += residuals[i] * residuals[i];
  }
  const double sigma_db = std::sqrt(squares / (n - 2.0));
  double pair_products = 0.0;
  double pairs = 0.0;
  for (const auto& [begin, end] : report_links) {
    for (size_t i = begin; i < end; ++i) {
      for (size_t j = i + 1; j < end; ++j) {
        pair_products += residuals[i] * residuals[j];
        pairs += 1.0;
      }
    }
  }
  const double rho =
      pairs > 0.0 ? std::clamp(pair_products / pairs / (sigma_db * sigma_db), 0.0, 0.95) : 0.0;

  RadioModelSpec spec = setup.spec();
  spec.kind = PropagationKind::kLogDistance;
  spec.log_distance.ref_power_dbm = std::clamp(intercept, -kMaxAbsPowerDbm, kMaxAbsPowerDbm);
  // A slope that rises with distance (a broken table) is refused by the
  // model's Check(); keep it in range and say so in the source.
  spec.log_distance.path_loss_exponent =
      std::clamp(-slope, kMinPathLossExponent, kMaxPathLossExponent);
  spec.log_distance.shadowing_sigma_db = std::min(sigma_db, kMaxShadowingSigmaDb);
  spec.shadowing_correlation = rho;
  // The fit is for every cell: over a table's own P0 and n too, which would
  // otherwise take precedence over the model's defaults.
  for (const RadioCell& cell : setup.cells()) {
    if (!cell.ref_power_dbm && !cell.path_loss_exponent) continue;
    CellModelOverride& values = spec.cells[cell.cell_id];
    values.ref_power_dbm = spec.log_distance.ref_power_dbm;
    values.path_loss_exponent = spec.log_distance.path_loss_exponent;
  }
  spec.source = "pooled least-squares log-distance fit over " + std::to_string(x.size()) +
                " links of " + std::to_string(counts.reports) + " reports with truth (" +
                reports_source + "): exponent " + FormatShortest(-slope) + ", P0 " +
                FormatShortest(intercept) + " dBm at 1 m, sigma " + FormatShortest(sigma_db) +
                " dB; no censoring or saturation treatment";
  return spec;
}

}  // namespace bimodal
