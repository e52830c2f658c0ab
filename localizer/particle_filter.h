// The particle filter's core, generic over the particle's state (issue 10):
// weights kept in logs, systematic resampling, the effective sample size,
// KLD sampling of the particle count (Fox 2003), and progressive correction
// (Oudjane and Musso 2000): the evidence of one measurement applied in steps
// of its likelihood raised to powers that sum to one, each followed by
// resampling and a Metropolis-Hastings move, so that the evidence counts
// once whatever the number of steps.
//
// The paper (3.3, eq. 7-9) iterates until the "error mean" (the weighted mean
// distance of the particles to the estimate) falls below a threshold. Here
// that threshold decides the schedule: while the cloud's error mean exceeds
// it, each step takes the largest power that keeps the effective sample size
// at `target_ess` of the particles (found by bisection); once the error mean
// is at most the threshold, the rest of the evidence is applied in one step.
// A smaller threshold gives more, gentler steps (a better-explored
// posterior); the iterations reported are the steps taken.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "shared/util/random.h"

namespace bimodal {

// Weights from log-weights, summing to one (log-sum-exp). All -inf gives
// all zero.
std::vector<double> NormalizedWeights(const std::vector<double>& log_weights);

// log sum exp(values); -inf for none.
double LogSumExp(const std::vector<double>& values);

// 1 / sum w^2 of normalised weights.
double EffectiveSampleSize(const std::vector<double>& weights);

// `count` indices drawn by systematic resampling (one uniform offset, strata
// of 1 / count; Kitagawa 1996), in increasing order.
std::vector<size_t> SystematicResample(const std::vector<double>& weights, size_t count,
                                       Random& random);

// An index drawn with `probabilities` (summing to one) by one uniform
// number; the last index when rounding leaves the uniform above the sum.
size_t DrawCategorical(const std::vector<double>& probabilities, Random& random);

// Fox's bound (2003, eq. 9) on the particles needed for the KLD between the
// sample-based and the true posterior to stay below `epsilon` with
// probability 1 - delta, `z` the upper 1 - delta quantile of the standard
// normal, over `occupied_bins` histogram bins: (k - 1) / (2 epsilon)
// (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z)^3; 1 for k <= 1.
size_t KldSampleSize(size_t occupied_bins, double epsilon, double z);

// The largest power in (0, remaining] for which the weights exp(log_weights
// + power * log_likelihoods) keep an effective sample size of at least
// `target_ess` of their number (bisection on the power, 30 halvings); the
// whole `remaining` when that already does.
double TemperingStep(const std::vector<double>& log_weights,
                     const std::vector<double>& log_likelihoods, double remaining,
                     double target_ess);

struct ProgressiveCorrectionOptions {
  // Error mean (m) below which the rest of the evidence is applied at once.
  double error_mean_threshold_m = 5.0;
  double target_ess = 0.5;  // share of the particles each step keeps effective
  int max_steps = 20;       // the last one applies what remains
  int moves_per_step = 2;   // Metropolis-Hastings moves after each resampling

  void Check() const;  // ConfigError naming the field
};

struct CorrectionReport {
  int steps = 0;
  std::vector<double> powers;       // of each step, summing to 1
  std::vector<double> error_means;  // of the weighted cloud after each step (m)
  double log_evidence = 0.0;        // log of the measurement's marginal likelihood
  double acceptance = 0.0;          // share of accepted moves
  // Every particle had zero weight (the measurement impossible under the
  // prior); the cloud and the moments below are then not updated.
  bool degenerate = false;
  // The weighted cloud after the last step, before its resampling (eq. 9):
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  std::vector<Eigen::Vector2d> positions;
  std::vector<double> weights;
};

// The weighted mean of `positions` and its weighted covariance.
void WeightedMoments(const std::vector<Eigen::Vector2d>& positions,
                     const std::vector<double>& weights, Eigen::Vector2d* mean,
                     Eigen::Matrix2d* covariance);

// The weighted mean distance of `positions` to their weighted mean (the
// paper's error mean).
double ErrorMean(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& weights);

// Progressive correction of `particles` (with `log_weights`, any scale) by
// one measurement. `model` offers, for a State s:
//   double LogLikelihood(const State& s)     log p(measurement | s), the full evidence
//   double LogPrior(const State& s)          the target's prior, up to a constant
//                                            (-inf where impossible)
//   void PrepareMoves(const std::vector<State>& cloud)   before each round of moves
//   State Propose(const State& s, Random&)   a symmetric random-walk proposal
//   void ResampleModes(State& s, double power, Random&)  a Gibbs draw of the
//                                            discrete modes given the rest, at the
//                                            tempered likelihood
//   Eigen::Vector2d Position(const State& s)
// On return the particles are resampled to equal weights (log_weights all 0).
template <class State, class Model>
CorrectionReport ProgressiveCorrection(std::vector<State>& particles,
                                       std::vector<double>& log_weights, Model& model,
                                       const ProgressiveCorrectionOptions& options,
                                       Random& random) {
  const size_t n = particles.size();
  CorrectionReport report;
  std::vector<double> log_likelihoods(n);
  for (size_t i = 0; i < n; ++i) log_likelihoods[i] = model.LogLikelihood(particles[i]);
  std::vector<Eigen::Vector2d> positions(n);
  double applied = 0.0;
  // The prior cloud's error mean decides the first step.
  for (size_t i = 0; i < n; ++i) positions[i] = model.Position(particles[i]);
  double error_mean = ErrorMean(positions, NormalizedWeights(log_weights));
  int accepted = 0, proposed = 0;
  while (applied < 1.0 && n > 0) {
    const double remaining = 1.0 - applied;
    const bool last =
        report.steps + 1 >= options.max_steps || error_mean <= options.error_mean_threshold_m;
    double power = last
                       ? remaining
                       : TemperingStep(log_weights, log_likelihoods, remaining, options.target_ess);
    if (remaining - power < 1e-9) power = remaining;
    // Incremental evidence: sum of the normalised previous weights times L^power.
    const std::vector<double> previous = NormalizedWeights(log_weights);
    std::vector<double> terms(n, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < n; ++i) {
      if (previous[i] > 0.0) terms[i] = std::log(previous[i]) + power * log_likelihoods[i];
      log_weights[i] += power * log_likelihoods[i];
      if (std::isnan(log_weights[i])) log_weights[i] = -std::numeric_limits<double>::infinity();
    }
    report.log_evidence += LogSumExp(terms);
    applied = power >= remaining ? 1.0 : applied + power;
    ++report.steps;
    report.powers.push_back(power);
    const std::vector<double> weights = NormalizedWeights(log_weights);
    if (!(EffectiveSampleSize(weights) > 0.0)) {  // every particle impossible
      report.degenerate = true;
      break;
    }
    for (size_t i = 0; i < n; ++i) positions[i] = model.Position(particles[i]);
    error_mean = ErrorMean(positions, weights);
    report.error_means.push_back(error_mean);
    if (applied >= 1.0) {
      WeightedMoments(positions, weights, &report.mean, &report.covariance);
      report.positions = positions;
      report.weights = weights;
    }
    // Resample to equal weights, then move at the evidence applied so far.
    const std::vector<size_t> picks = SystematicResample(weights, n, random);
    std::vector<State> resampled;
    std::vector<double> resampled_likelihoods;
    resampled.reserve(n);
    resampled_likelihoods.reserve(n);
    for (const size_t pick : picks) {
      resampled.push_back(particles[pick]);
      resampled_likelihoods.push_back(log_likelihoods[pick]);
    }
    particles.swap(resampled);
    log_likelihoods.swap(resampled_likelihoods);
    std::fill(log_weights.begin(), log_weights.end(), 0.0);
    for (int move = 0; move < options.moves_per_step; ++move) {
      model.PrepareMoves(particles);
      for (size_t i = 0; i < n; ++i) {
        State candidate = model.Propose(particles[i], random);
        const double candidate_prior = model.LogPrior(candidate);
        ++proposed;
        if (candidate_prior > -std::numeric_limits<double>::infinity()) {
          const double candidate_likelihood = model.LogLikelihood(candidate);
          const double log_ratio = candidate_prior + applied * candidate_likelihood -
                                   model.LogPrior(particles[i]) - applied * log_likelihoods[i];
          if (std::log(random.Uniform()) < log_ratio) {
            particles[i] = candidate;
            log_likelihoods[i] = candidate_likelihood;
            ++accepted;
          }
        }
        model.ResampleModes(particles[i], applied, random);
        log_likelihoods[i] = model.LogLikelihood(particles[i]);
      }
    }
  }
  report.acceptance = proposed > 0 ? static_cast<double>(accepted) / proposed : 0.0;
  return report;
}

}  // namespace bimodal
