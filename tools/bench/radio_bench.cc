// The radio estimators' time per report, against the RSS-weighted centroid
// (the baseline) run side by side, and the measurement model's likelihood at
// 1,000 positions (what the particle filter asks of it per report); the
// fingerprint's likelihood at the same 1,000 positions beside it, the
// fingerprint estimators, the fingerprint's training, and the fusion
// filter's update by particle count (radio alone, single shot).
//
// Reports: the simulator's radio network with its defaults (12 sites around a
// 500 m square, log-distance with per-cell P0 and n, sigma 6 dB, rho 0.5,
// RxLev quantisation, the 7 strongest cells heard), at 200 phones drawn
// uniformly in the square, seed 1. Estimators with their default options.
// Counters: the median error (m) and the share of reports whose error is
// within the reported radius, over the same 200 reports.
// Fingerprint: trained (temperature 1, no held-out calibration) on 2,000
// further reports of the same network at uniform positions in the square,
// seed 2, with the simulator's own model as the prior.
// Run: build/release/bin/radio_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "localizer/fingerprint_estimators.h"
#include "localizer/fusion.h"
#include "localizer/radio_estimators.h"
#include "localizer/radio_problem.h"
#include "tools/sim/radio_sim.h"

namespace bimodal {
namespace {

struct Problems {
  std::shared_ptr<const PropagationModel> model;
  RadioSimulator simulator;
  std::unique_ptr<CellIndex> index;
  std::vector<RadioObservation> observations;
  std::vector<Eigen::Vector2d> truth;
  RadioContext context;
};

const Problems& GetProblems() {
  static const Problems* problems = [] {
    RadioSimOptions options;
    const EnuFrame frame(Geodetic{43.4723, -80.5449, 0.0});
    const CellLayout layout = MakeCellLayout(options, frame, 1);
    auto model = std::make_shared<LogDistanceModel>(LogDistanceOptions());
    auto* out =
        new Problems{model, RadioSimulator(layout.cells, model, options, 1), nullptr, {}, {}, {}};
    out->index = std::make_unique<CellIndex>(out->simulator.cells());
    out->context.model = model.get();
    out->context.shadowing_correlation = options.shadowing_correlation;
    Random random(1);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d position(random.Uniform(-250.0, 250.0), random.Uniform(-250.0, 250.0));
      const Report report = out->simulator.MakeReport("r" + std::to_string(i), position, random);
      out->observations.push_back(Observe(report, *out->index));
      out->truth.push_back(position);
    }
    return out;
  }();
  return *problems;
}

void BM_RadioEstimate(benchmark::State& state, RadioMethod method) {
  const Problems& problems = GetProblems();
  const auto estimator = MakeRadioEstimator(method, RadioEstimatorOptions());
  size_t next = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        estimator->Estimate(problems.observations[next], problems.context).position_in_enu);
    next = (next + 1) % problems.observations.size();
  }
  std::vector<double> errors;
  int covered = 0;
  for (size_t i = 0; i < problems.observations.size(); ++i) {
    const RadioFix fix = estimator->Estimate(problems.observations[i], problems.context);
    errors.push_back((fix.position_in_enu - problems.truth[i]).norm());
    if (errors.back() <= fix.radius_m) ++covered;
  }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  state.counters["median_error_m"] = errors[errors.size() / 2];
  state.counters["coverage"] = covered / static_cast<double>(errors.size());
}

BENCHMARK_CAPTURE(BM_RadioEstimate, centroid_baseline, RadioMethod::kCentroid);
BENCHMARK_CAPTURE(BM_RadioEstimate, strongest, RadioMethod::kStrongestCell);
BENCHMARK_CAPTURE(BM_RadioEstimate, ml, RadioMethod::kMaximumLikelihood);
BENCHMARK_CAPTURE(BM_RadioEstimate, wnls, RadioMethod::kLeastSquares);
BENCHMARK_CAPTURE(BM_RadioEstimate, circles, RadioMethod::kCircles);

// 1,000 positions on a 40 m x 25 m grid.
std::vector<Eigen::Vector2d> GridPositions() {
  std::vector<Eigen::Vector2d> positions;
  for (int row = 0; row < 40; ++row) {
    for (int column = 0; column < 25; ++column) {
      positions.emplace_back(-500.0 + 40.0 * column, -500.0 + 25.0 * row);
    }
  }
  return positions;
}

// 1,000 positions as a particle cloud would hold them: uniform in the square.
std::vector<Eigen::Vector2d> CloudPositions() {
  Random random(3);
  std::vector<Eigen::Vector2d> positions;
  for (int i = 0; i < 1000; ++i) {
    positions.emplace_back(random.Uniform(-250.0, 250.0), random.Uniform(-250.0, 250.0));
  }
  return positions;
}

// One report's model log-likelihood at 1,000 positions (the baseline of the
// fingerprint's below).
void BM_RssLikelihood1000(benchmark::State& state, const std::vector<Eigen::Vector2d>& positions) {
  const Problems& problems = GetProblems();
  size_t next = 0;
  for (auto _ : state) {
    const RssLikelihood likelihood(problems.observations[next], problems.context);
    double sum = 0.0;
    for (const Eigen::Vector2d& position : positions) sum += likelihood.LogLikelihood(position);
    benchmark::DoNotOptimize(sum);
    next = (next + 1) % problems.observations.size();
  }
}
BENCHMARK_CAPTURE(BM_RssLikelihood1000, grid, GridPositions());
BENCHMARK_CAPTURE(BM_RssLikelihood1000, cloud_baseline, CloudPositions());

struct FingerprintProblems {
  std::unique_ptr<RadioSetup> setup;
  std::vector<Report> training_reports;
  TrainingSet training;
  std::shared_ptr<FingerprintModel> model;
  std::vector<RadioObservation> observations;
  std::vector<Eigen::Vector2d> truth;
};

const FingerprintProblems& GetFingerprintProblems() {
  static const FingerprintProblems* problems = [] {
    const Problems& base = GetProblems();
    RadioSimOptions options;
    const EnuFrame frame(Geodetic{43.4723, -80.5449, 0.0});
    const CellLayout layout = MakeCellLayout(options, frame, 1);
    auto* out = new FingerprintProblems;
    out->setup =
        std::make_unique<RadioSetup>(layout.records, RadioModelSpec(), "cells", frame.origin());
    Random random(2);
    std::vector<TruthRecord> truth;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector2d position(random.Uniform(-250.0, 250.0), random.Uniform(-250.0, 250.0));
      const std::string id = "t" + std::to_string(i);
      out->training_reports.push_back(base.simulator.MakeReport(id, position, random));
      TruthRecord record;
      record.report_id = id;
      record.position = frame.ToGeodetic(Eigen::Vector3d(position.x(), position.y(), 0.0));
      record.position.alt_m = 0.0;
      truth.push_back(record);
    }
    out->training = MakeTrainingSet(*out->setup, out->training_reports, truth, "training");
    out->model = std::make_shared<FingerprintModel>(
        FingerprintModel::Train(*out->setup, out->training, FingerprintOptions()));
    out->model->Bind(*out->setup);
    Random test_random(1);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d position(test_random.Uniform(-250.0, 250.0),
                                     test_random.Uniform(-250.0, 250.0));
      const Report report =
          base.simulator.MakeReport("r" + std::to_string(i), position, test_random);
      out->observations.push_back(out->setup->Observe(report));
      out->truth.push_back(position);
    }
    return out;
  }();
  return *problems;
}

void BM_FingerprintLikelihoodCloud1000(benchmark::State& state) {
  const FingerprintProblems& problems = GetFingerprintProblems();
  const std::vector<Eigen::Vector2d> positions = CloudPositions();
  size_t next = 0;
  for (auto _ : state) {
    FingerprintModel::ReportLikelihood likelihood(*problems.model, problems.observations[next]);
    double sum = 0.0;
    for (const Eigen::Vector2d& position : positions) sum += likelihood.LogLikelihood(position);
    benchmark::DoNotOptimize(sum);
    next = (next + 1) % problems.observations.size();
  }
}
BENCHMARK(BM_FingerprintLikelihoodCloud1000);

void BM_FingerprintEstimate(benchmark::State& state, RadioMethod method) {
  const FingerprintProblems& problems = GetFingerprintProblems();
  const auto estimator = MakeFingerprintEstimator(method, RadioEstimatorOptions(), problems.model);
  size_t next = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        estimator->Estimate(problems.observations[next], problems.setup->context())
            .position_in_enu);
    next = (next + 1) % problems.observations.size();
  }
  std::vector<double> errors;
  for (size_t i = 0; i < problems.observations.size(); ++i) {
    const RadioFix fix = estimator->Estimate(problems.observations[i], problems.setup->context());
    errors.push_back((fix.position_in_enu - problems.truth[i]).norm());
  }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  state.counters["median_error_m"] = errors[errors.size() / 2];
}
BENCHMARK_CAPTURE(BM_FingerprintEstimate, fingerprint, RadioMethod::kFingerprint);
BENCHMARK_CAPTURE(BM_FingerprintEstimate, knn, RadioMethod::kNearestNeighbours);

// The fusion filter (issue 10) on radio alone, one report per update from a
// fresh cloud (single-shot mode), by particle count: the radio fix it draws
// about (ml) computed once per report outside the timing, the update
// (proposal, progressive correction with its moves, the estimate) timed.
// Items: particles x heard cells per update, so items/s is the update cost.
// Counters over the 200 reports: the median error and the radius's coverage
// (ml alone: BM_RadioEstimate/ml above), and the mean iterations.
// The fusion filter's radio evidence of each of the 200 reports: the ml fix,
// the search box, the likelihood.
std::vector<RadioEvidence> FusionEvidence() {
  const Problems& problems = GetProblems();
  const auto ml = MakeRadioEstimator(RadioMethod::kMaximumLikelihood, RadioEstimatorOptions());
  std::vector<RadioEvidence> evidence;
  for (const RadioObservation& observation : problems.observations) {
    RadioEvidence radio;
    radio.observation = observation;
    radio.fix = ml->Estimate(observation, problems.context);
    radio.area = SearchBox(observation, problems.context, 3.5, 35000.0);
    auto likelihood = std::make_shared<RssLikelihood>(observation, problems.context);
    radio.log_likelihood = [likelihood](const Eigen::Vector2d& x) {
      return likelihood->LogLikelihood(x);
    };
    evidence.push_back(std::move(radio));
  }
  return evidence;
}

void BM_FusionUpdate(benchmark::State& state) {
  const Problems& problems = GetProblems();
  const std::vector<RadioEvidence> evidence = FusionEvidence();
  FusionOptions options;
  options.particles = static_cast<int>(state.range(0));
  options.min_particles = std::min(options.min_particles, options.particles);
  size_t next = 0, cells = 0;
  for (auto _ : state) {
    FusionFilter filter(options);
    benchmark::DoNotOptimize(filter.Update(std::nullopt, &evidence[next], nullptr).position_in_enu);
    cells += evidence[next].observation.links.size();
    next = (next + 1) % evidence.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(cells) * options.particles);
  std::vector<double> errors;
  int covered = 0, iterations = 0;
  for (size_t i = 0; i < evidence.size(); ++i) {
    options.seed = i + 1;
    FusionFilter filter(options);
    const FusionEstimate e = filter.Update(std::nullopt, &evidence[i], nullptr);
    errors.push_back((e.position_in_enu - problems.truth[i]).norm());
    covered += errors.back() <= e.radius_m ? 1 : 0;
    iterations += e.iterations;
  }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  state.counters["median_error_m"] = errors[errors.size() / 2];
  state.counters["coverage"] = covered / static_cast<double>(errors.size());
  state.counters["filter_iterations"] = iterations / static_cast<double>(errors.size());
}
BENCHMARK(BM_FusionUpdate)->Arg(25)->Arg(100)->Arg(300)->Arg(1000)->Arg(3000);

// The two-filter smoother's step (FusionFilter::Smooth, issue 10) beside the
// tracking update it follows (the baseline): a phone at rest reporting the
// first report every 2 s, 1000 particles forward, the backward filter's cloud
// thinned to `kernels` (0: the baseline, the forward filter's Update). Items:
// particles x kernels per smoothing step (particles x heard cells per update).
void BM_FusionSmooth(benchmark::State& state, int kernels) {
  const RadioEvidence evidence = FusionEvidence().front();
  FusionOptions options;
  options.smoother_kernels = std::max(kernels, 1);
  FusionOptions backward_options = options;
  backward_options.seed = 2;
  FusionFilter filter(options), backward(backward_options);
  FusionEstimate last;
  for (int k = 0; k < 5; ++k) {
    backward.Update(-2.0 * k, &evidence, nullptr);
    last = filter.Update(2.0 * k, &evidence, nullptr);
  }
  const CloudSample later = backward.Sample(static_cast<size_t>(options.smoother_kernels));
  Random random(1);
  double t = 10.0;
  int64_t items = 0;
  for (auto _ : state) {
    if (kernels == 0) {
      benchmark::DoNotOptimize(filter.Update(t, &evidence, nullptr).position_in_enu);
      t += 2.0;
      items += static_cast<int64_t>(filter.particles().size() * evidence.observation.links.size());
    } else {
      benchmark::DoNotOptimize(
          filter.Smooth(last, &evidence, nullptr, later, 2.0, random).value().position_in_enu);
      items += static_cast<int64_t>(filter.particles().size() * later.positions.size());
    }
  }
  state.SetItemsProcessed(items);
  state.counters["particles"] = static_cast<double>(filter.particles().size());
}
BENCHMARK_CAPTURE(BM_FusionSmooth, track_update_baseline, 0);
BENCHMARK_CAPTURE(BM_FusionSmooth, kernels_25, 25);
BENCHMARK_CAPTURE(BM_FusionSmooth, kernels_100, 100);
BENCHMARK_CAPTURE(BM_FusionSmooth, kernels_300, 300);

// Training on the 2,000 reports (kernel regression on the grid, no
// held-out calibration), and the file's size.
void BM_FingerprintTrain2000(benchmark::State& state) {
  const FingerprintProblems& problems = GetFingerprintProblems();
  size_t bytes = 0;
  for (auto _ : state) {
    const FingerprintModel model =
        FingerprintModel::Train(*problems.setup, problems.training, FingerprintOptions());
    bytes = model.num_entries();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["file_bytes"] = static_cast<double>(problems.model->Serialize().size());
}
BENCHMARK(BM_FingerprintTrain2000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bimodal

BENCHMARK_MAIN();
