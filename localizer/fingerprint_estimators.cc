#include "localizer/fingerprint_estimators.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "localizer/radio_solve.h"
#include "shared/util/error.h"
#include "shared/util/log.h"

namespace bimodal {
namespace {

class FingerprintMlEstimator final : public RadioEstimator {
 public:
  FingerprintMlEstimator(const RadioEstimatorOptions& options,
                         std::shared_ptr<const FingerprintModel> model)
      : options_(options), model_(std::move(model)) {}
  RadioMethod method() const override { return RadioMethod::kFingerprint; }

 protected:
  RadioFix EstimateFromCells(const RadioObservation& observation,
                             const RadioContext& context) const override {
    FingerprintModel::ReportLikelihood likelihood(*model_, observation);
    const EnuBox box = FingerprintSearchBox(*model_, observation, context, options_);
    const double flat_share = options_.occupancy_flat_share;
    const FingerprintModel& model = *model_;
    const GridPosterior posterior = ComputeGridPosterior(
        [&](const Eigen::Vector2d& x) {
          const double log_prior = flat_share < 1.0 ? model.LogOccupancy(x, flat_share) : 0.0;
          return likelihood.LogLikelihood(x) + log_prior;
        },
        box, options_);
    // The posterior mean about its mode: the mode's basin, smoothed.
    const double reach_m = model_->options().estimate_radius_m;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double total = 0.0;
    for (size_t i = 0; i < posterior.nodes.size(); ++i) {
      if ((posterior.nodes[i] - posterior.mode).norm() > reach_m) continue;
      sum += posterior.weights[i] * posterior.nodes[i];
      total += posterior.weights[i];
    }
    const Eigen::Vector2d estimate = total > 0.0 ? Eigen::Vector2d(sum / total) : posterior.mode;
    RadioFix fix = FixFromPosterior(posterior, estimate, options_.coverage);
    fix.status = RadioStatus::kOk;
    fix.cells_used = static_cast<int>(observation.links.size());
    return fix;
  }

 private:
  RadioEstimatorOptions options_;
  std::shared_ptr<const FingerprintModel> model_;
};

class NearestNeighbourEstimator final : public RadioEstimator {
 public:
  NearestNeighbourEstimator(const RadioEstimatorOptions& options,
                            std::shared_ptr<const FingerprintModel> model)
      : options_(options), model_(std::move(model)) {
    model_->setup();  // throws unless bound
    for (size_t c = 0; c < model_->cell_ids().size(); ++c) index_[model_->cell_ids()[c]] = c;
  }
  RadioMethod method() const override { return RadioMethod::kNearestNeighbours; }

 protected:
  RadioFix EstimateFromCells(const RadioObservation& observation,
                             const RadioContext& /*context*/) const override {
    std::vector<std::pair<uint16_t, double>> query;
    for (const RadioLink& link : observation.links) {
      const auto found = index_.find(link.cell->cell_id);
      if (found != index_.end())
        query.emplace_back(static_cast<uint16_t>(found->second), link.rss_dbm);
    }
    std::sort(query.begin(), query.end());
    const auto& neighbours = model_->neighbours();
    const double floor_dbm = model_->floor_dbm();
    std::vector<std::pair<double, size_t>> distances;
    distances.reserve(neighbours.size());
    for (size_t i = 0; i < neighbours.size(); ++i) {
      const auto& cells = neighbours[i].cells;
      double d2 = 0.0;
      size_t a = 0;
      size_t b = 0;
      while (a < query.size() || b < cells.size()) {
        double difference;
        if (b == cells.size() || (a < query.size() && query[a].first < cells[b].first)) {
          difference = query[a++].second - floor_dbm;
        } else if (a == query.size() || cells[b].first < query[a].first) {
          difference = cells[b++].second - floor_dbm;
        } else {
          difference = query[a++].second - cells[b++].second;
        }
        d2 += difference * difference;
      }
      distances.emplace_back(d2, i);
    }
    const size_t k = std::min(distances.size(), static_cast<size_t>(model_->options().neighbours));
    std::partial_sort(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(k),
                      distances.end());
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < k; ++i) mean += neighbours[distances[i].second].position_in_enu;
    mean /= static_cast<double>(k);
    RadioFix fix = IsotropicFix(mean, model_->meta().neighbour_radius_m, options_.coverage);
    fix.cells_used = static_cast<int>(query.size());
    return fix;
  }

 private:
  RadioEstimatorOptions options_;
  std::shared_ptr<const FingerprintModel> model_;
  std::unordered_map<std::string, size_t> index_;
};

// The inner fold of a track for validation: a hash unrelated to TrackFold.
int ValidationFold(const std::string& track_id, int folds) {
  return TrackFold("validation:" + track_id, folds);
}

RadioObservation ObservationOf(const RadioSetup& setup, const TrainingReport& report) {
  RadioObservation observation;
  for (const auto& [cell, rss_dbm] : report.heard) {
    observation.links.push_back({&setup.cells()[cell], rss_dbm});
  }
  observation.cells_heard = report.listed;
  return observation;
}

}  // namespace

void FingerprintTrainingOptions::Check() const {
  fingerprint.Check();
  estimator.Check();
  CheckOption(validation_folds >= 2, "fingerprint validation_folds must be >= 2");
  CheckOption(max_validation_reports >= 10, "fingerprint max_validation_reports must be >= 10");
}

FingerprintModel TrainFingerprint(const RadioSetup& setup, const TrainingSet& training,
                                  const FingerprintTrainingOptions& options) {
  options.Check();
  std::set<std::string> tracks;
  for (const TrainingReport& report : training.reports) tracks.insert(report.track_id);
  const bool by_track = tracks.size() >= 2;
  TrainingSet inner = training;
  inner.reports.clear();
  std::vector<const TrainingReport*> validation;
  for (size_t i = 0; i < training.reports.size(); ++i) {
    const TrainingReport& report = training.reports[i];
    const bool held = by_track ? ValidationFold(report.track_id, options.validation_folds) == 0
                               : i % static_cast<size_t>(options.validation_folds) == 0;
    if (held) {
      validation.push_back(&report);
    } else {
      inner.reports.push_back(report);
    }
  }
  if (!by_track) {
    LogWarning() << "fingerprint: the training reports have fewer than two tracks; the radii are "
                    "calibrated on every "
                 << options.validation_folds << "th report, which is optimistic";
  }
  double temperature = 1.0;
  double neighbour_radius_m = 0.0;
  int validation_used = 0;
  if (!validation.empty() && !inner.reports.empty()) {
    auto inner_model = std::make_shared<FingerprintModel>(
        FingerprintModel::Train(setup, inner, options.fingerprint));
    const size_t stride = std::max<size_t>(
        1, validation.size() / static_cast<size_t>(options.max_validation_reports) +
               (validation.size() % static_cast<size_t>(options.max_validation_reports) != 0));
    std::vector<const TrainingReport*> sample;
    for (size_t i = 0; i < validation.size(); i += stride) sample.push_back(validation[i]);
    validation_used = static_cast<int>(sample.size());
    const auto knn =
        MakeFingerprintEstimator(RadioMethod::kNearestNeighbours, options.estimator, inner_model);
    std::vector<double> knn_errors;
    for (const TrainingReport* report : sample) {
      const RadioFix fix = knn->Estimate(ObservationOf(setup, *report), setup.context());
      knn_errors.push_back((fix.position_in_enu - report->position_in_enu).norm());
    }
    neighbour_radius_m = CoverageQuantile(knn_errors, options.estimator.coverage);
    // Two rounds: t <- t / q^2, q the coverage quantile of error / radius.
    for (int round = 0; round < 2; ++round) {
      inner_model->mutable_meta().temperature = temperature;
      const auto ml =
          MakeFingerprintEstimator(RadioMethod::kFingerprint, options.estimator, inner_model);
      std::vector<double> ratios;
      for (const TrainingReport* report : sample) {
        const RadioFix fix = ml->Estimate(ObservationOf(setup, *report), setup.context());
        ratios.push_back((fix.position_in_enu - report->position_in_enu).norm() /
                         std::max(fix.radius_m, 1e-3));
      }
      const double q = CoverageQuantile(ratios, options.estimator.coverage);
      temperature = std::clamp(temperature / (q * q), 1e-3, 1.0);
    }
  } else {
    LogWarning() << "fingerprint: no held-out reports; temperature 1 and no nearest-neighbour "
                    "radius";
  }
  FingerprintModel model = FingerprintModel::Train(setup, training, options.fingerprint);
  FingerprintModel::Meta& meta = model.mutable_meta();
  meta.temperature = temperature;
  meta.coverage = options.estimator.coverage;
  meta.neighbour_radius_m = neighbour_radius_m;
  meta.validation_reports = validation_used;
  return model;
}

std::unique_ptr<RadioEstimator> MakeFingerprintEstimator(
    RadioMethod method, const RadioEstimatorOptions& options,
    std::shared_ptr<const FingerprintModel> model) {
  options.Check();
  if (model == nullptr) throw ConfigError("fingerprint estimator without a fingerprint");
  switch (method) {
    case RadioMethod::kFingerprint:
      return std::make_unique<FingerprintMlEstimator>(options, std::move(model));
    case RadioMethod::kNearestNeighbours:
      return std::make_unique<NearestNeighbourEstimator>(options, std::move(model));
    default:
      throw ConfigError(std::string("radio method '") + std::string(RadioMethodName(method)) +
                        "' is not a fingerprint method");
  }
}

EnuBox FingerprintSearchBox(const FingerprintModel& model, const RadioObservation& observation,
                            const RadioContext& context, const RadioEstimatorOptions& options) {
  const EnuBox extent = model.Extent();
  EnuBox box = SearchBox(observation, context, options.search_sigmas, options.max_range_m);
  box.min = box.min.cwiseMax(extent.min);
  box.max = box.max.cwiseMin(extent.max);
  // A search area outside the fingerprint's: the whole fingerprint (its
  // likelihood knows the model there too).
  if (!(box.Size().minCoeff() > 0.0)) box = extent;
  return box;
}

bool IsFingerprintMethod(RadioMethod method) {
  return method == RadioMethod::kFingerprint || method == RadioMethod::kNearestNeighbours;
}

std::unique_ptr<RadioEstimator> MakeAnyRadioEstimator(
    RadioMethod method, const RadioEstimatorOptions& options,
    std::shared_ptr<const FingerprintModel> model) {
  return IsFingerprintMethod(method) ? MakeFingerprintEstimator(method, options, std::move(model))
                                     : MakeRadioEstimator(method, options);
}

}  // namespace bimodal
