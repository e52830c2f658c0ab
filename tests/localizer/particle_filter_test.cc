// The particle filter's core (particle_filter.h): resampling, effective
// sample size, KLD sample sizes, tempering steps, and progressive correction
// against a Gaussian prior and likelihood whose posterior and evidence are
// known in closed form.
#include "localizer/particle_filter.h"

#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/helpers/random.h"

namespace bimodal {
namespace {

TEST(ParticleFilterTest, SystematicResamplingKeepsEachShareWithinOne) {
  Random random = testing::TestRandom();
  const std::vector<double> weights = {0.5, 0.0, 0.25, 0.125, 0.125};
  const std::vector<size_t> picks = SystematicResample(weights, 100, random);
  ASSERT_EQ(picks.size(), 100U);
  std::vector<int> counts(weights.size(), 0);
  for (const size_t pick : picks) ++counts[pick];
  for (size_t i = 0; i < weights.size(); ++i) {
    EXPECT_NEAR(counts[i], 100 * weights[i], 1.0) << i;  // the systematic scheme's bound
  }
  EXPECT_TRUE(std::is_sorted(picks.begin(), picks.end()));
  EXPECT_TRUE(SystematicResample({0.0, 0.0}, 10, random).empty());
}

TEST(ParticleFilterTest, CategoricalDrawsFollowTheirProbabilities) {
  Random random = testing::TestRandom();
  const std::vector<double> probabilities = {0.2, 0.0, 0.5, 0.3};
  std::vector<int> counts(probabilities.size(), 0);
  for (int i = 0; i < 10000; ++i) ++counts[DrawCategorical(probabilities, random)];
  for (size_t i = 0; i < probabilities.size(); ++i) {
    // Binomial standard deviation at most 50 in 10000 draws: 4 of them.
    EXPECT_NEAR(counts[i], 10000 * probabilities[i], 200.0) << i;
  }
  // Probabilities that round to less than one leave the rest to the last.
  EXPECT_EQ(DrawCategorical({0.0, 0.0}, random), 1u);
}

TEST(ParticleFilterTest, EffectiveSampleSizeAndWeights) {
  EXPECT_DOUBLE_EQ(EffectiveSampleSize(std::vector<double>(40, 0.025)), 40.0);
  EXPECT_DOUBLE_EQ(EffectiveSampleSize({0.0, 1.0, 0.0}), 1.0);
  EXPECT_DOUBLE_EQ(EffectiveSampleSize({0.0, 0.0}), 0.0);
  // log weights far below double's range still normalise.
  const std::vector<double> w = NormalizedWeights({-2000.0, -2000.0 + std::log(3.0)});
  EXPECT_NEAR(w[0], 0.25, 1e-12);
  EXPECT_NEAR(w[1], 0.75, 1e-12);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(NormalizedWeights({-inf, -inf}), std::vector<double>({0.0, 0.0}));
  EXPECT_EQ(LogSumExp({}), -inf);
}

TEST(ParticleFilterTest, KldSampleSizeMatchesFoxsBound) {
  // By hand from Fox (2003), eq. 9: k = 100 bins, epsilon 0.05, z 2.326:
  // 99 / 0.1 * (1 - 2/891 + sqrt(2/891) * 2.326)^3 = 990 * 1.107955^3 = 1346.5.
  EXPECT_EQ(KldSampleSize(100, 0.05, 2.326), 1347U);
  EXPECT_EQ(KldSampleSize(1, 0.05, 2.326), 1U);
  EXPECT_LT(KldSampleSize(10, 0.05, 2.326), KldSampleSize(20, 0.05, 2.326));
  EXPECT_GT(KldSampleSize(10, 0.02, 2.326), KldSampleSize(10, 0.05, 2.326));
}

TEST(ParticleFilterTest, TemperingStepHitsTheTargetEss) {
  Random random = testing::TestRandom();
  std::vector<double> log_weights(500, 0.0), log_likelihoods(500);
  for (double& l : log_likelihoods) l = -0.5 * std::pow(random.Normal(0.0, 20.0), 2.0);
  const double power = TemperingStep(log_weights, log_likelihoods, 1.0, 0.5);
  ASSERT_GT(power, 0.0);
  ASSERT_LT(power, 1.0);
  std::vector<double> tempered(500);
  for (size_t i = 0; i < tempered.size(); ++i) tempered[i] = power * log_likelihoods[i];
  EXPECT_NEAR(EffectiveSampleSize(NormalizedWeights(tempered)), 250.0, 2.0);
  // A flat likelihood takes all that remains at once.
  EXPECT_EQ(TemperingStep(log_weights, std::vector<double>(500, -3.0), 0.7, 0.5), 0.7);
}

// Prior N(0, prior_sigma^2 I), one measurement z ~ N(x, sigma^2 I).
struct GaussianModel {
  Eigen::Vector2d z = Eigen::Vector2d(5.0, -3.0);
  double prior_sigma = 10.0;
  double sigma = 1.0;
  double step = 1.0;

  double LogLikelihood(const Eigen::Vector2d& x) const {
    return -std::log(2.0 * M_PI * sigma * sigma) - 0.5 * (x - z).squaredNorm() / (sigma * sigma);
  }
  double LogPrior(const Eigen::Vector2d& x) const {
    return -0.5 * x.squaredNorm() / (prior_sigma * prior_sigma);
  }
  void PrepareMoves(const std::vector<Eigen::Vector2d>& cloud) {
    Eigen::Vector2d mean;
    Eigen::Matrix2d covariance;
    WeightedMoments(cloud, std::vector<double>(cloud.size(), 1.0), &mean, &covariance);
    step = std::sqrt(covariance.trace());
  }
  Eigen::Vector2d Propose(const Eigen::Vector2d& x, Random& random) const {
    return x + step * Eigen::Vector2d(random.Normal(0.0, 1.0), random.Normal(0.0, 1.0));
  }
  void ResampleModes(Eigen::Vector2d& /*x*/, double /*power*/, Random& /*random*/) const {}
  Eigen::Vector2d Position(const Eigen::Vector2d& x) const { return x; }
};

CorrectionReport Correct(double threshold_m, uint64_t seed, std::vector<Eigen::Vector2d>* cloud) {
  Random random(seed);
  GaussianModel model;
  std::vector<Eigen::Vector2d> particles(4000);
  for (Eigen::Vector2d& p : particles) {
    p = Eigen::Vector2d(random.Normal(0.0, model.prior_sigma),
                        random.Normal(0.0, model.prior_sigma));
  }
  std::vector<double> log_weights(particles.size(), 0.0);
  ProgressiveCorrectionOptions options;
  options.error_mean_threshold_m = threshold_m;
  CorrectionReport report = ProgressiveCorrection(particles, log_weights, model, options, random);
  if (cloud) *cloud = particles;
  return report;
}

TEST(ParticleFilterTest, ProgressiveCorrectionCountsTheEvidenceOnce) {
  // Closed form: posterior mean z * 100 / 101, variance 100 / 101 per axis;
  // evidence N(z; 0, 101 I).
  const Eigen::Vector2d z(5.0, -3.0);
  const Eigen::Vector2d mean = z * 100.0 / 101.0;
  const double variance = 100.0 / 101.0;
  const double log_evidence = -std::log(2.0 * M_PI * 101.0) - 0.5 * z.squaredNorm() / 101.0;
  // Threshold 0: gentle steps, each keeping half the particles effective;
  // 1000: one step of plain importance sampling from the prior, whose
  // effective sample size is about 4000 * 2 / 101 = 79 (Kong's estimate for
  // these Gaussians), so its mean has a standard error of 0.11 m, not 0.016.
  for (const auto& [threshold, tolerance] : {std::pair{0.0, 0.08}, std::pair{1000.0, 0.45}}) {
    std::vector<Eigen::Vector2d> cloud;
    const CorrectionReport report = Correct(threshold, 7, &cloud);
    double total = 0.0;
    for (const double p : report.powers) total += p;
    EXPECT_NEAR(total, 1.0, 1e-12) << threshold;
    // Gentle steps: the mean's standard error is 0.016 m, the variance's
    // 2.2%; bounds of 5 and 4 standard errors, as resampled clouds are
    // correlated.
    EXPECT_NEAR(report.mean.x(), mean.x(), tolerance) << threshold;
    EXPECT_NEAR(report.mean.y(), mean.y(), tolerance) << threshold;
    EXPECT_NEAR(report.covariance(0, 0), variance, 5.0 * tolerance / 4.0) << threshold;
    EXPECT_NEAR(report.covariance(1, 1), variance, 5.0 * tolerance / 4.0) << threshold;
    // The evidence's relative standard error is about 1 / sqrt(ESS).
    EXPECT_NEAR(report.log_evidence, log_evidence, 2.5 * tolerance) << threshold;
    // The moved cloud is still the posterior.
    Eigen::Vector2d moved_mean;
    Eigen::Matrix2d moved_covariance;
    WeightedMoments(cloud, std::vector<double>(cloud.size(), 1.0), &moved_mean, &moved_covariance);
    EXPECT_NEAR((moved_mean - mean).norm(), 0.0, 0.1) << threshold;
    EXPECT_NEAR(moved_covariance.trace(), 2.0 * variance, 0.2) << threshold;
    EXPECT_GT(report.acceptance, 0.1) << threshold;
  }
  // Threshold 0 takes gentle steps (the likelihood is 100 times narrower
  // than the prior); a large one applies everything at once.
  EXPECT_GT(Correct(0.0, 7, nullptr).steps, 2);
  EXPECT_EQ(Correct(1000.0, 7, nullptr).steps, 1);
}

TEST(ParticleFilterTest, ProgressiveCorrectionIsDeterministic) {
  std::vector<Eigen::Vector2d> a, b;
  const CorrectionReport first = Correct(0.5, 11, &a);
  const CorrectionReport second = Correct(0.5, 11, &b);
  EXPECT_EQ(first.mean, second.mean);
  EXPECT_EQ(first.powers, second.powers);
  EXPECT_EQ(a, b);
  EXPECT_NE(Correct(0.5, 12, nullptr).mean, first.mean);
}

}  // namespace
}  // namespace bimodal
