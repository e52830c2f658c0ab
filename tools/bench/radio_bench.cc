// The radio estimators' time per report, against the RSS-weighted centroid
// (the baseline) run side by side, and the measurement model's likelihood at
// 1,000 positions (what the particle filter asks of it per report).
//
// Reports: the simulator's radio network with its defaults (12 sites around a
// 500 m square, log-distance with per-cell P0 and n, sigma 6 dB, rho 0.5,
// RxLev quantisation, the 7 strongest cells heard), at 200 phones drawn
// uniformly in the square, seed 1. Estimators with their default options.
// Counters: the median error (m) and the share of reports whose error is
// within the reported radius, over the same 200 reports.
// Run: build/release/bin/radio_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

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

// One report's log-likelihood at 1,000 positions on a 40 m x 25 m grid.
void BM_RssLikelihood1000(benchmark::State& state) {
  const Problems& problems = GetProblems();
  std::vector<Eigen::Vector2d> positions;
  for (int row = 0; row < 40; ++row) {
    for (int column = 0; column < 25; ++column) {
      positions.emplace_back(-500.0 + 40.0 * column, -500.0 + 25.0 * row);
    }
  }
  size_t next = 0;
  for (auto _ : state) {
    const RssLikelihood likelihood(problems.observations[next], problems.context);
    double sum = 0.0;
    for (const Eigen::Vector2d& position : positions) sum += likelihood.LogLikelihood(position);
    benchmark::DoNotOptimize(sum);
    next = (next + 1) % problems.observations.size();
  }
}
BENCHMARK(BM_RssLikelihood1000);

}  // namespace
}  // namespace bimodal

BENCHMARK_MAIN();
