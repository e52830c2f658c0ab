#include "localizer/particle_filter.h"

#include "shared/util/error.h"

namespace bimodal {

double LogSumExp(const std::vector<double>& values) {
  double top = -std::numeric_limits<double>::infinity();
  for (const double v : values) top = std::max(top, v);
  if (!std::isfinite(top)) return top;
  double sum = 0.0;
  for (const double v : values) sum += std::exp(v - top);
  return top + std::log(sum);
}

std::vector<double> NormalizedWeights(const std::vector<double>& log_weights) {
  std::vector<double> weights(log_weights.size(), 0.0);
  const double total = LogSumExp(log_weights);
  if (!std::isfinite(total)) return weights;
  for (size_t i = 0; i < log_weights.size(); ++i) weights[i] = std::exp(log_weights[i] - total);
  return weights;
}

double EffectiveSampleSize(const std::vector<double>& weights) {
  double sum = 0.0, squares = 0.0;
  for (const double w : weights) {
    sum += w;
    squares += w * w;
  }
  return squares > 0.0 ? sum * sum / squares : 0.0;
}

std::vector<size_t> SystematicResample(const std::vector<double>& weights, size_t count,
                                       Random& random) {
  std::vector<size_t> picks;
  picks.reserve(count);
  double total = 0.0;
  for (const double w : weights) total += w;
  if (count == 0 || weights.empty() || !(total > 0.0)) return picks;
  const double step = total / static_cast<double>(count);
  double target = random.Uniform() * step;
  double cumulative = weights[0];
  size_t i = 0;
  for (size_t k = 0; k < count; ++k) {
    while (cumulative <= target && i + 1 < weights.size()) cumulative += weights[++i];
    picks.push_back(i);
    target += step;
  }
  return picks;
}

size_t DrawCategorical(const std::vector<double>& probabilities, Random& random) {
  double u = random.Uniform();
  for (size_t i = 0; i + 1 < probabilities.size(); ++i) {
    if (u < probabilities[i]) return i;
    u -= probabilities[i];
  }
  return probabilities.empty() ? 0 : probabilities.size() - 1;
}

size_t KldSampleSize(size_t occupied_bins, double epsilon, double z) {
  if (occupied_bins <= 1) return 1;
  const double k = static_cast<double>(occupied_bins - 1);
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + std::sqrt(a) * z;
  return static_cast<size_t>(std::ceil(k / (2.0 * epsilon) * c * c * c));
}

double TemperingStep(const std::vector<double>& log_weights,
                     const std::vector<double>& log_likelihoods, double remaining,
                     double target_ess) {
  const double wanted = target_ess * static_cast<double>(log_weights.size());
  std::vector<double> trial(log_weights.size());
  const auto ess_at = [&](double power) {
    for (size_t i = 0; i < trial.size(); ++i) {
      trial[i] = log_weights[i] + power * log_likelihoods[i];
      if (std::isnan(trial[i])) trial[i] = -std::numeric_limits<double>::infinity();
    }
    return EffectiveSampleSize(NormalizedWeights(trial));
  };
  if (ess_at(remaining) >= wanted) return remaining;
  double low = 0.0, high = remaining;
  for (int i = 0; i < 30; ++i) {
    const double middle = 0.5 * (low + high);
    (ess_at(middle) >= wanted ? low : high) = middle;
  }
  // A step of at least 1/1000 of what remains, so that the schedule ends.
  return std::max(low, 1e-3 * remaining);
}

void ProgressiveCorrectionOptions::Check() const {
  CheckOption(error_mean_threshold_m >= 0.0, "error_mean_threshold_m must be >= 0");
  CheckOption(target_ess > 0.0 && target_ess < 1.0, "target_ess must be in (0, 1)");
  CheckOption(max_steps >= 1, "max_steps must be >= 1");
  CheckOption(moves_per_step >= 0, "moves_per_step must be >= 0");
}

void WeightedMoments(const std::vector<Eigen::Vector2d>& positions,
                     const std::vector<double>& weights, Eigen::Vector2d* mean,
                     Eigen::Matrix2d* covariance) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  double total = 0.0;
  for (size_t i = 0; i < positions.size(); ++i) {
    m += weights[i] * positions[i];
    total += weights[i];
  }
  if (total > 0.0) m /= total;
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < positions.size(); ++i) {
    const Eigen::Vector2d d = positions[i] - m;
    c += weights[i] * d * d.transpose();
  }
  if (total > 0.0) c /= total;
  *mean = m;
  *covariance = c;
}

double ErrorMean(const std::vector<Eigen::Vector2d>& positions,
                 const std::vector<double>& weights) {
  Eigen::Vector2d mean;
  Eigen::Matrix2d covariance;
  WeightedMoments(positions, weights, &mean, &covariance);
  double sum = 0.0, total = 0.0;
  for (size_t i = 0; i < positions.size(); ++i) {
    sum += weights[i] * (positions[i] - mean).norm();
    total += weights[i];
  }
  return total > 0.0 ? sum / total : 0.0;
}

}  // namespace bimodal
