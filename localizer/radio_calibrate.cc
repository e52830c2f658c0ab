#include "localizer/radio_calibrate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <ceres/ceres.h>

#include "shared/util/error.h"
#include "shared/util/numbers.h"
#include "shared/util/timer.h"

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

// ---------------------------------------------------------------------------
// The robust, censored, hierarchical fit.

namespace bimodal {
namespace {

constexpr double kInverseSqrt2Pi = 0.3989422804014327;

enum class LinkKind : uint8_t { kHeard, kSaturated, kUnheard };

struct FitLink {
  int cell = 0;
  double x = 0.0;      // 10 log10(distance / 1 m)
  double value = 0.0;  // the power heard, or the censoring limit
  LinkKind kind = LinkKind::kHeard;
  int report = 0;
};

struct LinkTerm {
  double nll = 0.0;
  double d_mean = 0.0;     // d nll / d mean
  double d_sigma = 0.0;    // d nll / d sigma
  double d_missing = 0.0;  // d nll / d (share of unheard cells missing regardless)
};

// Parameters: P0, n, log sigma, logit of the missing share; then dP_c for
// every cell and dn_c for every cell when per cell.
constexpr int kPooled = 4;

LinkTerm EvaluateLink(const FitLink& link, double mean, double sigma, double missing,
                      const CalibrationOptions& options) {
  LinkTerm term;
  if (link.kind != LinkKind::kUnheard && missing > 0.0) {
    // Heard: it was not missing, with probability 1 - missing.
    term = EvaluateLink(link, mean, sigma, 0.0, options);
    term.nll -= std::log1p(-missing);
    term.d_missing = 1.0 / (1.0 - missing);
    return term;
  }
  if (link.kind == LinkKind::kHeard) {
    const double z = (link.value - mean) / sigma;
    const double inlier =
        (1.0 - options.outlier_share) * kInverseSqrt2Pi * std::exp(-0.5 * z * z) / sigma;
    const double density = inlier + options.outlier_share / options.outlier_range_db;
    term.nll = -std::log(density);
    term.d_mean = -(inlier * z / sigma) / density;
    term.d_sigma = -(inlier * (z * z - 1.0) / sigma) / density;
    return term;
  }
  // Saturated: P(y >= limit) = Phi((mean - limit) / sigma); unheard:
  // P(y < limit) = Phi((limit - mean) / sigma), or missing with its share.
  const double sign = link.kind == LinkKind::kSaturated ? 1.0 : -1.0;
  const double w = sign * (mean - link.value) / sigma;
  if (link.kind == LinkKind::kUnheard && missing > 0.0) {
    const double below = std::exp(LogNormalCdf(w));
    const double probability = missing + (1.0 - missing) * below;
    const double ratio = (1.0 - missing) * kInverseSqrt2Pi * std::exp(-0.5 * w * w) / probability;
    term.nll = -std::log(probability);
    term.d_mean = ratio / sigma;
    term.d_sigma = ratio * w / sigma;
    term.d_missing = -(1.0 - below) / probability;
    return term;
  }
  const double mills = InverseMillsRatio(w);
  term.nll = -LogNormalCdf(w);
  term.d_mean = -sign * mills / sigma;
  term.d_sigma = mills * w / sigma;
  return term;
}

class TobitObjective final : public ceres::FirstOrderFunction {
 public:
  TobitObjective(const std::vector<FitLink>& links, int num_cells, bool per_cell,
                 const CalibrationOptions& options)
      : links_(links), num_cells_(num_cells), per_cell_(per_cell), options_(options) {}

  int NumParameters() const override { return per_cell_ ? kPooled + 2 * num_cells_ : kPooled; }

  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    const double sigma = std::exp(parameters[2]);
    if (!std::isfinite(sigma) || sigma < 1e-3) return false;
    const double missing = options_.censoring ? 1.0 / (1.0 + std::exp(-parameters[3])) : 0.0;
    const double* ref_offsets = parameters + kPooled;
    const double* exponent_offsets = parameters + kPooled + num_cells_;
    double total = 0.0;
    std::vector<double> g(static_cast<size_t>(NumParameters()), 0.0);
    for (const FitLink& link : links_) {
      const double ref = parameters[0] + (per_cell_ ? ref_offsets[link.cell] : 0.0);
      const double exponent = parameters[1] + (per_cell_ ? exponent_offsets[link.cell] : 0.0);
      const LinkTerm term = EvaluateLink(link, ref - exponent * link.x, sigma, missing, options_);
      total += term.nll;
      g[0] += term.d_mean;
      g[1] -= term.d_mean * link.x;
      g[2] += term.d_sigma * sigma;
      g[3] += term.d_missing * missing * (1.0 - missing);
      if (per_cell_) {
        g[kPooled + link.cell] += term.d_mean;
        g[kPooled + num_cells_ + link.cell] -= term.d_mean * link.x;
      }
    }
    if (per_cell_) {
      const double ref_precision =
          1.0 / (options_.ref_power_prior_db * options_.ref_power_prior_db);
      const double exponent_precision = 1.0 / (options_.exponent_prior * options_.exponent_prior);
      for (int c = 0; c < num_cells_; ++c) {
        total += 0.5 * ref_precision * ref_offsets[c] * ref_offsets[c] +
                 0.5 * exponent_precision * exponent_offsets[c] * exponent_offsets[c];
        g[kPooled + c] += ref_precision * ref_offsets[c];
        g[kPooled + num_cells_ + c] += exponent_precision * exponent_offsets[c];
      }
    }
    // Per link, so that the solver's tolerances do not depend on the size.
    const double scale = 1.0 / static_cast<double>(links_.size());
    *cost = total * scale;
    if (gradient != nullptr) {
      for (size_t i = 0; i < g.size(); ++i) gradient[i] = g[i] * scale;
    }
    return std::isfinite(total);
  }

 private:
  const std::vector<FitLink>& links_;
  int num_cells_;
  bool per_cell_;
  CalibrationOptions options_;
};

int Minimise(const std::vector<FitLink>& links, int num_cells, bool per_cell,
             const CalibrationOptions& options, std::vector<double>& parameters) {
  ceres::GradientProblem problem(new TobitObjective(links, num_cells, per_cell, options));
  ceres::GradientProblemSolver::Options solver;
  solver.line_search_direction_type = ceres::LBFGS;
  solver.max_num_iterations = 500;
  solver.function_tolerance = 1e-9;
  solver.gradient_tolerance = 1e-8;
  solver.parameter_tolerance = 1e-8;
  solver.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(solver, problem, parameters.data(), &summary);
  if (!std::isfinite(summary.final_cost)) {
    throw std::runtime_error("radio calibration: the fit diverged (" + summary.message + ")");
  }
  return static_cast<int>(summary.iterations.size());
}

}  // namespace

double LogNormalCdf(double w) {
  if (w > -8.0) return std::log(0.5 * std::erfc(-w / std::sqrt(2.0)));
  // Phi(w) = phi(w) / -w (1 - 1/w^2 + 3/w^4 - ...) for w -> -infinity.
  const double w2 = w * w;
  return -0.5 * w2 - std::log(-w) + std::log(kInverseSqrt2Pi) +
         std::log(1.0 - 1.0 / w2 + 3.0 / (w2 * w2));
}

double InverseMillsRatio(double w) {
  if (w > -8.0) {
    return kInverseSqrt2Pi * std::exp(-0.5 * w * w) / (0.5 * std::erfc(-w / std::sqrt(2.0)));
  }
  const double w2 = w * w;
  return -w / (1.0 - 1.0 / w2 + 3.0 / (w2 * w2));
}

void CalibrationOptions::Check() const {
  CheckOption(ref_power_prior_db > 0.0 && std::isfinite(ref_power_prior_db),
              "calibration.ref_power_prior_db must be positive");
  CheckOption(exponent_prior > 0.0 && std::isfinite(exponent_prior),
              "calibration.exponent_prior must be positive");
  CheckOption(outlier_share >= 0.0 && outlier_share < 0.5,
              "calibration.outlier_share must be in [0, 0.5)");
  CheckOption(outlier_range_db > 0.0 && std::isfinite(outlier_range_db),
              "calibration.outlier_range_db must be positive");
  CheckOption(std::isfinite(censor_radius_m) && censor_radius_m > 0.0,
              "calibration.censor_radius_m must be positive");
  CheckOption(unheard_missing_share >= 0.0 && unheard_missing_share < 1.0,
              "calibration.unheard_missing_share must be in [0, 1)");
}

RadioModelSpec FitLogDistance(const RadioSetup& setup, const TrainingSet& training,
                              const CalibrationOptions& options, const std::string& reports_source,
                              CalibrationFit* fit) {
  options.Check();
  const Timer timer;
  const std::vector<RadioCell>& cells = setup.cells();
  const int num_cells = static_cast<int>(cells.size());
  const RadioContext& context = setup.context();
  std::vector<FitLink> links;
  std::vector<bool> heard_cell(cells.size(), false);
  CalibrationFit out;
  for (size_t r = 0; r < training.reports.size(); ++r) {
    const TrainingReport& report = training.reports[r];
    for (const auto& [cell, rss_dbm] : report.heard) {
      const double distance_m =
          std::max(LinkDistanceM(context, cells[cell], report.position_in_enu), kMinRangeM);
      FitLink link{cell, 10.0 * std::log10(distance_m), rss_dbm, LinkKind::kHeard,
                   static_cast<int>(r)};
      if (options.censoring && training.saturation_dbm && rss_dbm >= *training.saturation_dbm) {
        link.kind = LinkKind::kSaturated;
        link.value = *training.saturation_dbm;
        ++out.saturated_links;
      }
      links.push_back(link);
      heard_cell[cell] = true;
    }
  }
  out.heard_links = static_cast<int64_t>(links.size());
  if (links.size() < 10) {
    throw InputError(reports_source, 0, "report_id",
                     "only " + std::to_string(links.size()) +
                         " links have a truth and a known cell; a fit needs at least 10");
  }
  if (options.censoring) {
    const std::vector<std::vector<int>> measurable =
        CellsHeardNear(training, num_cells, options.censor_radius_m);
    for (size_t r = 0; r < training.reports.size(); ++r) {
      const TrainingReport& report = training.reports[r];
      const bool full = report.listed >= training.max_reported;
      const double limit =
          full ? report.heard.back().second + training.level_step_db : training.floor_dbm;
      std::vector<bool> in_report(cells.size(), false);
      for (const auto& heard : report.heard) in_report[heard.first] = true;
      for (const int c : measurable[r]) {
        if (in_report[c]) continue;
        const double distance_m =
            std::max(LinkDistanceM(context, cells[c], report.position_in_enu), kMinRangeM);
        links.push_back(
            {c, 10.0 * std::log10(distance_m), limit, LinkKind::kUnheard, static_cast<int>(r)});
        ++out.unheard_links;
      }
    }
  }

  // Start from least squares on the heard links.
  double mean_x = 0.0;
  double mean_y = 0.0;
  const double count = static_cast<double>(out.heard_links);
  for (int64_t i = 0; i < out.heard_links; ++i) {
    mean_x += links[i].x / count;
    mean_y += links[i].value / count;
  }
  double sxx = 0.0;
  double sxy = 0.0;
  for (int64_t i = 0; i < out.heard_links; ++i) {
    sxx += (links[i].x - mean_x) * (links[i].x - mean_x);
    sxy += (links[i].x - mean_x) * (links[i].value - mean_y);
  }
  if (!(sxx > 1e-6 * count)) {
    throw InputError(reports_source, 0, "report_id",
                     "every fitted link has the same distance: no slope to fit");
  }
  const double slope = sxy / sxx;
  double squares = 0.0;
  for (int64_t i = 0; i < out.heard_links; ++i) {
    const double r = links[i].value - (mean_y + slope * (links[i].x - mean_x));
    squares += r * r;
  }
  std::vector<double> parameters = {
      mean_y - slope * mean_x, -slope, std::log(std::max(std::sqrt(squares / count), 1.0)),
      std::log(options.unheard_missing_share / (1.0 - options.unheard_missing_share))};
  out.iterations = Minimise(links, num_cells, false, options, parameters);
  if (options.per_cell) {
    parameters.resize(kPooled + 2 * static_cast<size_t>(num_cells), 0.0);
    out.iterations += Minimise(links, num_cells, true, options, parameters);
  }
  const double sigma = std::exp(parameters[2]);
  auto cell_ref = [&](int c) {
    return parameters[0] + (options.per_cell ? parameters[kPooled + c] : 0.0);
  };
  auto cell_exponent = [&](int c) {
    return parameters[1] + (options.per_cell ? parameters[kPooled + num_cells + c] : 0.0);
  };
  // rho from the heard, unclipped residuals of cell pairs within a report.
  double pair_products = 0.0;
  double pairs = 0.0;
  for (size_t begin = 0; begin < static_cast<size_t>(out.heard_links);) {
    size_t end = begin;
    while (end < static_cast<size_t>(out.heard_links) && links[end].report == links[begin].report) {
      ++end;
    }
    for (size_t i = begin; i < end; ++i) {
      if (links[i].kind != LinkKind::kHeard) continue;
      const double ri =
          links[i].value - (cell_ref(links[i].cell) - cell_exponent(links[i].cell) * links[i].x);
      for (size_t j = i + 1; j < end; ++j) {
        if (links[j].kind != LinkKind::kHeard) continue;
        const double rj =
            links[j].value - (cell_ref(links[j].cell) - cell_exponent(links[j].cell) * links[j].x);
        pair_products += ri * rj;
        pairs += 1.0;
      }
    }
    begin = end;
  }
  out.missing_share = options.censoring ? 1.0 / (1.0 + std::exp(-parameters[3])) : 0.0;
  out.ref_power_dbm = parameters[0];
  out.path_loss_exponent = parameters[1];
  out.shadowing_sigma_db = sigma;
  out.shadowing_correlation =
      pairs > 0.0 ? std::clamp(pair_products / pairs / (sigma * sigma), 0.0, 0.95) : 0.0;

  RadioModelSpec spec = setup.spec();
  spec.kind = PropagationKind::kLogDistance;
  spec.log_distance.ref_power_dbm = std::clamp(parameters[0], -kMaxAbsPowerDbm, kMaxAbsPowerDbm);
  spec.log_distance.path_loss_exponent =
      std::clamp(parameters[1], kMinPathLossExponent, kMaxPathLossExponent);
  spec.log_distance.shadowing_sigma_db = std::min(sigma, kMaxShadowingSigmaDb);
  spec.shadowing_correlation = out.shadowing_correlation;
  spec.cells.clear();
  for (int c = 0; c < num_cells; ++c) {
    const bool own = options.per_cell && heard_cell[c];
    if (!own && !cells[c].ref_power_dbm && !cells[c].path_loss_exponent) continue;
    CellModelOverride& values = spec.cells[cells[c].cell_id];
    values.ref_power_dbm =
        std::clamp(own ? cell_ref(c) : parameters[0], -kMaxAbsPowerDbm, kMaxAbsPowerDbm);
    values.path_loss_exponent = std::clamp(own ? cell_exponent(c) : parameters[1],
                                           kMinPathLossExponent, kMaxPathLossExponent);
    if (own) ++out.cells_fitted;
  }
  out.seconds = timer.ElapsedSeconds();
  spec.source = std::string(options.censoring ? "censored" : "heard-only") +
                " maximum-likelihood " + (options.per_cell ? "per-cell" : "pooled") +
                " log-distance fit over " + std::to_string(out.heard_links) + " heard links (" +
                std::to_string(out.saturated_links) + " saturated) and " +
                std::to_string(out.unheard_links) + " unheard links of " +
                std::to_string(training.reports.size()) + " reports (" + reports_source +
                "): pooled exponent " + FormatShortest(parameters[1]) + ", P0 " +
                FormatShortest(parameters[0]) + " dBm at 1 m, sigma " + FormatShortest(sigma) +
                " dB, rho " + FormatShortest(out.shadowing_correlation) +
                ", unheard-regardless share " + FormatShortest(out.missing_share);
  if (fit != nullptr) *fit = out;
  return spec;
}

}  // namespace bimodal
