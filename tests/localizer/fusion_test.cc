// The fusion filter (fusion.h) on evidence of known shape: a Gaussian radio
// likelihood (sigma 30 m unless a test says otherwise) and visual candidates
// (sigma 0.3 m), single shot and tracked, so that the right answers are
// known in closed form; and LocateAll's progress steps (locate.h).
#include "localizer/fusion.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "localizer/cloud_estimates.h"
#include "localizer/locate.h"
#include "localizer/radio_localize.h"
#include "shared/util/error.h"
#include "tests/helpers/random.h"

namespace bimodal {
namespace {

constexpr double kRadioSigma = 30.0;

// Radio evidence centred on `measured` (the likelihood's peak and the fix).
RadioEvidence Radio(const Eigen::Vector2d& measured, double sigma = kRadioSigma) {
  RadioEvidence radio;
  radio.fix.status = RadioStatus::kOk;
  radio.fix.position_in_enu = measured;
  radio.fix.covariance = sigma * sigma * Eigen::Matrix2d::Identity();
  radio.fix.radius_m = 2.4477 * sigma;
  radio.area = EnuBox{measured.array() - 8.0 * sigma, measured.array() + 8.0 * sigma};
  radio.log_likelihood = [measured, sigma](const Eigen::Vector2d& x) {
    return -0.5 * (x - measured).squaredNorm() / (sigma * sigma);
  };
  return radio;
}

VisionEvidence Vision(const Eigen::Vector2d& position, double sigma = 0.3) {
  VisionEvidence vision;
  vision.accepted = true;
  VisualCandidate candidate;
  candidate.position = position;
  candidate.covariance = sigma * sigma * Eigen::Matrix2d::Identity();
  candidate.prior = 0.9;
  vision.candidates.push_back(candidate);
  return vision;
}

// 4000 particles. A right fix's answer is its posterior's peak, found from
// the pose (VisualPeak), with no Monte Carlo error: over seeds 1-30, with
// 4000 or 1000 particles, 1.4 mm from a 0.3 m fix 14 m from a 30 m radio's
// peak (the radio's pull), and the fix itself without radio.
FusionEstimate Single(const RadioEvidence* radio, const VisionEvidence* vision, uint64_t seed = 1) {
  FusionOptions options;
  options.particles = 4000;
  options.seed = seed;
  FusionFilter filter(options);
  return filter.Update(std::nullopt, radio, vision);
}

TEST(FusionTest, RadioAloneGivesTheRadioPosterior) {
  const RadioEvidence radio = Radio({100.0, 50.0});
  const FusionEstimate e = Single(&radio, nullptr);
  EXPECT_EQ(e.status, "ok");
  EXPECT_TRUE(e.radio_used);
  EXPECT_FALSE(e.vision_used);
  // 4000 particles: the densest particle, 0.70 m RMS from the peak over
  // seeds 1-30 (1.5 m at worst).
  EXPECT_NEAR((e.position_in_enu - Eigen::Vector2d(100.0, 50.0)).norm(), 0.0, 4.0);
  // Posterior sigma 30 m per axis: covariance 900, the 95% circle 73.4 m.
  EXPECT_NEAR(e.covariance(0, 0), 900.0, 150.0);
  EXPECT_NEAR(e.radius_m, 2.4477 * kRadioSigma, 8.0);
  EXPECT_GE(e.iterations, 1);
}

TEST(FusionTest, RadioAloneAnswersWhereThePosteriorPeaks) {
  // A radio likelihood of two parts, as the masts' powers can fit two
  // places: 30% of it within 20 m sigma of (0, 0), 70% spread over 150 m
  // sigma about (300, 0). Its peak is the narrow part's (density 1.2e-4
  // per m^2 against 5.0e-6 at the other's centre), as the ml would answer;
  // its mean (210, 0) lies between the parts, where neither puts the phone.
  // A fresh cloud's answer is its densest particle: 0.70 m from the peak
  // with seed 1, 2.0 m at worst over seeds 1-10 (some 1200 of 4000
  // particles in the narrow part); the weighted means 197-221 m east.
  RadioEvidence radio = Radio({0.0, 0.0});
  radio.area = EnuBox{Eigen::Array2d(-600.0, -600.0), Eigen::Array2d(900.0, 600.0)};
  radio.log_likelihood = [](const Eigen::Vector2d& x) {
    const auto part = [&x](const Eigen::Vector2d& at, double sigma, double share) {
      return share / (2.0 * M_PI * sigma * sigma) *
             std::exp(-0.5 * (x - at).squaredNorm() / (sigma * sigma));
    };
    return std::log(part({0.0, 0.0}, 20.0, 0.3) + part({300.0, 0.0}, 150.0, 0.7));
  };
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const FusionEstimate e = Single(&radio, nullptr, seed);
    EXPECT_LT(e.position_in_enu.norm(), 5.0) << "seed " << seed;
    if (seed == 1) {
      EXPECT_NEAR(e.weighted_mean.x(), 210.0, 20.0);
    }
  }
}

TEST(CloudEstimatesTest, TheDensestCentreLiesInTheLargerPartNotBetween) {
  // Two parts of 15 m sigma 200 m apart, 600 and 400 points: the mean (80,
  // 0) lies between them. The kernel (half the 50 m radius, 25 m, above
  // Silverman's 22 m for this spread) has its mode in the larger part (seed
  // 1: 1.2 m from its centre), with all but a few of its points within 50 m
  // (599).
  Random random(1);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 1000; ++i) {
    const double x = i < 600 ? 0.0 : 200.0;
    points.emplace_back(random.Normal(x, 15.0), random.Normal(0.0, 15.0));
  }
  const auto [center, near] = DensestCentre(points, 50.0);
  EXPECT_LT(center.norm(), 10.0);
  EXPECT_GT(near, 580u);
  EXPECT_LT(near, 601u);
  EXPECT_EQ(near, CountWithin(points, center, 50.0));
  // A cloud far narrower than the radius (a visual fix): its plain mean.
  std::vector<Eigen::Vector2d> fix;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 0; i < 100; ++i) {
    fix.emplace_back(random.Normal(10.0, 0.3), random.Normal(20.0, 0.3));
    mean += fix.back() / 100.0;
  }
  EXPECT_LT((DensestCentre(fix, 50.0).first - mean).norm(), 1e-3);
  EXPECT_EQ(DensestCentre(fix, 50.0).second, 100u);
  EXPECT_EQ(DensestCentre({}, 50.0).second, 0u);
}

TEST(FusionTest, ARightVisualFixWins) {
  // The fix 14 m from the radio peak, well inside its spread.
  const RadioEvidence radio = Radio({100.0, 50.0});
  const VisionEvidence vision = Vision({110.0, 40.0});
  const FusionEstimate e = Single(&radio, &vision);
  EXPECT_EQ(e.status, "ok");
  EXPECT_GT(e.vision_right_probability, 0.95);
  EXPECT_EQ(e.vision_place, 0);
  // Posterior: the fix's 0.3 m sigma, barely moved by the 30 m radio (the
  // right mode's peak, 1.4 mm from the fix). The wrong mode keeps 0.2%:
  // odds 0.9 / 0.1 times the radio posterior over the flat prior at the
  // fix, 0.90 / (2 pi 30^2) * 580^2 = 59.5, make 536 to 1.
  EXPECT_NEAR((e.position_in_enu - Eigen::Vector2d(110.0, 40.0)).norm(), 0.0, 0.05);
  EXPECT_LT(e.radius_m, 1.5);
  EXPECT_GT(e.radius_m, 0.4);
}

TEST(FusionTest, AWrongVisualFixFarAwayIsRejected) {
  // 300 m from the radio peak: 10 radio sigmas.
  const RadioEvidence radio = Radio({100.0, 50.0});
  const VisionEvidence vision = Vision({400.0, 50.0});
  const FusionEstimate e = Single(&radio, &vision);
  EXPECT_LT(e.vision_right_probability, 0.05);
  EXPECT_NEAR((e.position_in_enu - Eigen::Vector2d(100.0, 50.0)).norm(), 0.0, 6.0);
  EXPECT_NEAR(e.radius_m, 2.4477 * kRadioSigma, 12.0);
}

TEST(FusionTest, AConcentratedFixLessProbableThanTheRadioIsTheAnswer) {
  // A radio of 100 m sigma (the city's). The fix 370 m from its peak: odds
  // 0.9 / 0.1 times exp(-370^2 / (2 100^2)) * 1700^2 / (2 pi 100^2) = 0.44,
  // so P(right) = 0.31 (seeds 1-20: 0.308 mean, 0.025 sd; the fix chosen
  // every time, 3.3 mm from it, the radio's pull). The right mode holds that within
  // the fix's 0.3 m; the wrong mode's 0.69 spreads as the radio, 11.8% of it
  // within 50 m of its peak (0.082). So the answer most likely within
  // decision_radius_m (50 m) is the fix; the most probable mode is the
  // radio's.
  const RadioEvidence radio = Radio({100.0, 50.0}, 100.0);
  const VisionEvidence vision = Vision({470.0, 50.0});
  const FusionEstimate e = Single(&radio, &vision);
  EXPECT_NEAR(e.vision_right_probability, 0.31, 0.1);
  EXPECT_EQ(e.vision_place, 0);
  EXPECT_NEAR((e.position_in_enu - Eigen::Vector2d(470.0, 50.0)).norm(), 0.0, 0.1);
  // The radius holds the whole cloud, the radio's part too.
  EXPECT_GT(e.radius_m, 370.0);

  FusionOptions options;
  options.particles = 4000;
  options.seed = 1;                 // Single's
  options.decision_radius_m = 0.0;  // the most probable mode
  FusionFilter filter(options);
  const FusionEstimate probable = filter.Update(std::nullopt, &radio, &vision);
  EXPECT_EQ(probable.vision_place, -1);
  EXPECT_EQ(probable.vision_right_probability, e.vision_right_probability);  // the same cloud
  EXPECT_NEAR((probable.position_in_enu - Eigen::Vector2d(100.0, 50.0)).norm(), 0.0, 20.0);

  // 440 m: odds 0.026, P(right) = 0.025, below the wrong mode's 0.115
  // within 50 m: the radio's answer (seeds 1-20: P 0.026 mean, 0.0024 sd;
  // the radio's mode every time, 5.6 m from the peak at worst).
  const VisionEvidence unlikely = Vision({540.0, 50.0});
  const FusionEstimate u = Single(&radio, &unlikely);
  EXPECT_NEAR(u.vision_right_probability, 0.025, 0.02);
  EXPECT_EQ(u.vision_place, -1);
  EXPECT_NEAR((u.position_in_enu - Eigen::Vector2d(100.0, 50.0)).norm(), 0.0, 20.0);
}

TEST(FusionTest, AModeWithTooSmallAShareIsNoAnswer) {
  // A radio of 500 m sigma, the fix 2216 m from its peak: odds 0.9 / 0.1
  // times exp(-2216^2 / (2 500^2)) * 8100^2 / (2 pi 500^2) = 0.020, P(right)
  // = 0.020: some 80 of 4000 particles. Within 50 m of the radio's peak lies
  // 0.5% of its 0.98 (about 20 particles), so by decision_radius_m alone
  // the fix would be the answer; below decision_min_share (5%) it is not.
  // Seeds 1-20: P 0.0201 mean, 0.0025 sd; the radio's mode every time, 18 m
  // from its peak at worst (a 500 m posterior); without the floor the fix
  // every time, 0.8 mm from it (some 80 particles, but the answer is the
  // fix's peak).
  const RadioEvidence radio = Radio({100.0, 50.0}, 500.0);
  const VisionEvidence vision = Vision({2316.0, 50.0});
  const FusionEstimate e = Single(&radio, &vision);
  EXPECT_NEAR(e.vision_right_probability, 0.02, 0.015);
  EXPECT_EQ(e.vision_place, -1);
  EXPECT_NEAR((e.position_in_enu - Eigen::Vector2d(100.0, 50.0)).norm(), 0.0, 100.0);

  FusionOptions options;
  options.particles = 4000;
  options.seed = 1;
  options.decision_min_share = 0.0;
  FusionFilter filter(options);
  const FusionEstimate any = filter.Update(std::nullopt, &radio, &vision);
  EXPECT_EQ(any.vision_place, 0);
  EXPECT_NEAR((any.position_in_enu - Eigen::Vector2d(2316.0, 50.0)).norm(), 0.0, 0.3);
}

TEST(FusionTest, VisionAloneAndNoEvidence) {
  // Without radio, the odds stay at the prior (0.9 right); the estimate is
  // the fix itself (above), the radius holds the wrong mode's 10% spread
  // over the domain too, so it is tens of metres. The wrong mode's share is
  // carried by the proposal's flat sixth (weighted), so its error is about
  // three times the binomial one: 0.06 allows two of those.
  const VisionEvidence vision = Vision({10.0, 20.0});
  const FusionEstimate e = Single(nullptr, &vision);
  EXPECT_EQ(e.status, "ok");
  EXPECT_NEAR(e.vision_right_probability, 0.9, 0.06);
  EXPECT_NEAR((e.position_in_enu - Eigen::Vector2d(10.0, 20.0)).norm(), 0.0, 0.05);
  EXPECT_GT(e.radius_m, 10.0);
  const FusionEstimate none = Single(nullptr, nullptr);
  EXPECT_EQ(none.status, "failed");
  EXPECT_FALSE(none.reason.empty());
}

TEST(FusionTest, SameSeedSameEstimate) {
  const RadioEvidence radio = Radio({100.0, 50.0});
  const VisionEvidence vision = Vision({110.0, 40.0});
  const FusionEstimate a = Single(&radio, &vision, 5);
  const FusionEstimate b = Single(&radio, &vision, 5);
  EXPECT_EQ(a.position_in_enu, b.position_in_enu);
  EXPECT_EQ(a.radius_m, b.radius_m);
  EXPECT_EQ(a.cloud, b.cloud);
  // Another seed, another cloud (the answer, the fix's peak, is the same).
  const FusionEstimate c = Single(&radio, &vision, 6);
  EXPECT_NE(c.cloud, a.cloud);
  EXPECT_NE(c.radius_m, a.radius_m);
  EXPECT_LT((c.position_in_enu - a.position_in_enu).norm(), 1e-9);
}

// The Kalman filter of the same constant-velocity model (piecewise-constant
// acceleration, Bar-Shalom et al. 2001, 6.3.2) on position measurements: the
// optimum the particle filter should come close to.
class KalmanTrack {
 public:
  KalmanTrack(double acceleration_sigma, double measurement_sigma)
      : q_(acceleration_sigma * acceleration_sigma), r_(measurement_sigma * measurement_sigma) {}
  Eigen::Vector2d Update(double dt, const Eigen::Vector2d& z) {
    if (!started_) {
      x_ << z, 0.0, 0.0;
      p_.setZero();
      p_.diagonal() << r_, r_, 25.0, 25.0;  // the filter's 5 m/s initial speed sigma
      started_ = true;
      return z;
    }
    Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
    f(0, 2) = f(1, 3) = dt;
    Eigen::Matrix<double, 4, 2> g = Eigen::Matrix<double, 4, 2>::Zero();
    g(0, 0) = g(1, 1) = 0.5 * dt * dt;
    g(2, 0) = g(3, 1) = dt;
    x_ = f * x_;
    p_ = f * p_ * f.transpose() + q_ * g * g.transpose();
    Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
    h(0, 0) = h(1, 1) = 1.0;
    const Eigen::Matrix2d s = h * p_ * h.transpose() + r_ * Eigen::Matrix2d::Identity();
    const Eigen::Matrix<double, 4, 2> k = p_ * h.transpose() * s.inverse();
    x_ += k * (z - h * x_);
    p_ = (Eigen::Matrix4d::Identity() - k * h) * p_;
    return x_.head<2>();
  }

 private:
  double q_, r_;
  bool started_ = false;
  Eigen::Vector4d x_;
  Eigen::Matrix4d p_;
};

// The tracking tests' phone: driving east at 10 m/s and turning (1 m/s^2
// per axis), a report every 2 s with radio noise of kRadioSigma per axis
// (linear and Gaussian, where the Kalman filter and smoother of the same
// motion model are optimal); the test random stream's truth and reports.
struct DrivenTrack {
  std::vector<Eigen::Vector2d> truth, measured;
};
DrivenTrack DriveTrack(int reports) {
  Random random = testing::TestRandom();
  DrivenTrack track;
  Eigen::Vector2d at = Eigen::Vector2d::Zero(), velocity(10.0, 0.0);
  for (int k = 0; k < reports; ++k) {
    if (k > 0) {
      const Eigen::Vector2d a(random.Normal(0.0, 1.0), random.Normal(0.0, 1.0));
      at += velocity * 2.0 + 0.5 * a * 4.0;
      velocity += a * 2.0;
    }
    track.truth.push_back(at);
    track.measured.emplace_back(
        at + Eigen::Vector2d(random.Normal(0.0, kRadioSigma), random.Normal(0.0, kRadioSigma)));
  }
  return track;
}

TEST(FusionTest, TrackingComesCloseToTheKalmanFilter) {
  const DrivenTrack track = DriveTrack(150);
  FusionOptions options;
  options.seed = 3;
  options.track_radio_power = 1.0;  // independent noise: each report's full evidence
  FusionFilter filter(options);
  KalmanTrack kalman(options.acceleration_sigma_mps2, kRadioSigma);
  double single_sq = 0.0, tracked_sq = 0.0, kalman_sq = 0.0;
  int scored = 0, covered = 0;
  for (int k = 0; k < 150; ++k) {
    const double t = 2.0 * k;
    const Eigen::Vector2d& truth = track.truth[size_t(k)];
    const Eigen::Vector2d& measured = track.measured[size_t(k)];
    const RadioEvidence radio = Radio(measured);
    const FusionEstimate e = filter.Update(t, &radio, nullptr);
    const Eigen::Vector2d optimum = kalman.Update(2.0, measured);
    ASSERT_EQ(e.status, "ok") << k;
    EXPECT_EQ(e.restarted, k == 0);
    if (k < 10) continue;  // the start-up
    single_sq += (measured - truth).squaredNorm();
    tracked_sq += (e.position_in_enu - truth).squaredNorm();
    kalman_sq += (optimum - truth).squaredNorm();
    covered += (e.position_in_enu - truth).norm() <= e.radius_m ? 1 : 0;
    ++scored;
    EXPECT_LE(e.particles, options.particles);
    EXPECT_GE(e.particles, options.min_particles);
  }
  const double single_rms = std::sqrt(single_sq / scored);
  const double tracked_rms = std::sqrt(tracked_sq / scored);
  const double kalman_rms = std::sqrt(kalman_sq / scored);
  const double coverage = static_cast<double>(covered) / scored;
  std::cout << "[ measured ] single-report RMS " << single_rms << " m, tracked " << tracked_rms
            << " m, Kalman " << kalman_rms << " m; coverage " << coverage << "\n";
  // Within 15% of the optimum (1000 particles, KLD sampling, the speed bound
  // and the relocation share cost a little), and its radius honest.
  EXPECT_LT(tracked_rms, 1.15 * kalman_rms);
  EXPECT_GE(coverage, 0.9);
  EXPECT_LE(coverage, 0.99);
}

// The Rauch-Tung-Striebel smoother of KalmanTrack's model (Bar-Shalom et al.
// 2001, 8.6): the optimum the two-filter smoother should come close to.
std::vector<Eigen::Vector2d> RtsSmooth(double acceleration_sigma, double measurement_sigma,
                                       double dt, const std::vector<Eigen::Vector2d>& measured) {
  const double q = acceleration_sigma * acceleration_sigma;
  const double r = measurement_sigma * measurement_sigma;
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = f(1, 3) = dt;
  Eigen::Matrix<double, 4, 2> g = Eigen::Matrix<double, 4, 2>::Zero();
  g(0, 0) = g(1, 1) = 0.5 * dt * dt;
  g(2, 0) = g(3, 1) = dt;
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h(0, 0) = h(1, 1) = 1.0;
  const size_t n = measured.size();
  std::vector<Eigen::Vector4d> xf(n), xp(n);
  std::vector<Eigen::Matrix4d> pf(n), pp(n);
  for (size_t k = 0; k < n; ++k) {
    if (k == 0) {
      xp[k] << measured[0], 0.0, 0.0;
      pp[k].setZero();
      pp[k].diagonal() << 1e8, 1e8, 25.0, 25.0;  // flat in position, 5 m/s in speed
    } else {
      xp[k] = f * xf[k - 1];
      pp[k] = f * pf[k - 1] * f.transpose() + q * g * g.transpose();
    }
    const Eigen::Matrix2d s = h * pp[k] * h.transpose() + r * Eigen::Matrix2d::Identity();
    const Eigen::Matrix<double, 4, 2> gain = pp[k] * h.transpose() * s.inverse();
    xf[k] = xp[k] + gain * (measured[k] - h * xp[k]);
    pf[k] = (Eigen::Matrix4d::Identity() - gain * h) * pp[k];
  }
  std::vector<Eigen::Vector4d> xs = xf;
  for (size_t k = n - 1; k-- > 0;) {
    const Eigen::Matrix4d c = pf[k] * f.transpose() * pp[k + 1].inverse();
    xs[k] = xf[k] + c * (xs[k + 1] - xp[k + 1]);
  }
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector4d& x : xs) out.emplace_back(x.head<2>());
  return out;
}

TEST(FusionTest, SmoothingComesCloseToTheKalmanSmoother) {
  // The track of TrackingComesCloseToTheKalmanFilter: a backward filter
  // over the reversed times, its clouds thinned, then the forward filter
  // (that test's seed) and its smoother.
  constexpr int kReports = 150;
  const DrivenTrack track = DriveTrack(kReports);
  const std::vector<Eigen::Vector2d>& truth = track.truth;
  const std::vector<Eigen::Vector2d>& measured = track.measured;
  FusionOptions options;
  options.seed = 3;
  options.track_radio_power = 1.0;
  std::vector<RadioEvidence> radio;
  for (const Eigen::Vector2d& z : measured) radio.push_back(Radio(z));
  std::vector<CloudSample> later(kReports);
  FusionOptions backward_options = options;
  backward_options.seed = 4;
  FusionFilter backward(backward_options);
  for (int k = kReports; k-- > 0;) {
    ASSERT_EQ(backward.Update(-2.0 * k, &radio[size_t(k)], nullptr).status, "ok") << k;
    later[size_t(k)] = backward.Sample(size_t(options.smoother_kernels));
    ASSERT_EQ(later[size_t(k)].positions.size(), size_t(options.smoother_kernels));
  }
  FusionFilter filter(options);
  Random smoother_random(5);
  const std::vector<Eigen::Vector2d> optimum =
      RtsSmooth(options.acceleration_sigma_mps2, kRadioSigma, 2.0, measured);
  double filtered_sq = 0.0, smoothed_sq = 0.0, rts_sq = 0.0;
  int scored = 0, covered = 0;
  for (int k = 0; k + 1 < kReports; ++k) {
    const FusionEstimate e = filter.Update(2.0 * k, &radio[size_t(k)], nullptr);
    const std::optional<FusionEstimate> smooth =
        filter.Smooth(e, &radio[size_t(k)], nullptr, later[size_t(k) + 1], 2.0, smoother_random);
    ASSERT_TRUE(smooth.has_value()) << k;
    const FusionEstimate& s = *smooth;
    ASSERT_EQ(s.status, "ok") << k;
    EXPECT_EQ(s.restarted, k == 0);
    EXPECT_EQ(s.particles, e.particles);
    if (k < 10 || k + 10 >= kReports) continue;  // the ends, where either filter starts up
    filtered_sq += (e.position_in_enu - truth[size_t(k)]).squaredNorm();
    smoothed_sq += (s.position_in_enu - truth[size_t(k)]).squaredNorm();
    rts_sq += (optimum[size_t(k)] - truth[size_t(k)]).squaredNorm();
    covered += (s.position_in_enu - truth[size_t(k)]).norm() <= s.radius_m ? 1 : 0;
    ++scored;
  }
  const double filtered_rms = std::sqrt(filtered_sq / scored);
  const double smoothed_rms = std::sqrt(smoothed_sq / scored);
  const double rts_rms = std::sqrt(rts_sq / scored);
  const double coverage = static_cast<double>(covered) / scored;
  std::cout << "[ measured ] filtered RMS " << filtered_rms << " m, smoothed " << smoothed_rms
            << " m, RTS " << rts_rms << " m; coverage " << coverage << "\n";
  // These seeds: 19.0 m against the RTS's 14.5 and the filter's 28.2
  // (forward seeds 1-10, each with the next as the backward seed: 17.2-21.1
  // m, 1.18-1.46 times the RTS, 0.61-0.77 times the filter, coverage
  // 0.89-0.97; each answer its cloud's kernel density mode). The two
  // particle filters' own distance from the Kalman filter and the kernel
  // density's bandwidth cost the rest (with the central mean as the answer,
  // one Gaussian for the backward cloud instead of the kernels gave 18.3 m
  // here, but a median of 85.2 m against 79.6 m on Jiading, whose clouds
  // are not Gaussian).
  EXPECT_LT(smoothed_rms, 1.5 * rts_rms);
  EXPECT_LT(smoothed_rms, 0.8 * filtered_rms);
  EXPECT_GE(coverage, 0.9);
  EXPECT_LE(coverage, 0.99);
  // Nothing to smooth with: no later cloud, or a failed estimate.
  FusionFilter alone(options);
  Random other(5);
  const FusionEstimate first = alone.Update(0.0, &radio[0], nullptr);
  EXPECT_FALSE(alone.Smooth(first, &radio[0], nullptr, CloudSample(), 2.0, other));
  FusionEstimate failed = first;
  failed.status = "failed";
  EXPECT_FALSE(alone.Smooth(failed, &radio[0], nullptr, later[1], 2.0, other));
  options.track_occupancy = true;
  FusionFilter occupied(options);
  const FusionEstimate o = occupied.Update(0.0, &radio[0], nullptr);
  EXPECT_THROW((void)occupied.Smooth(o, &radio[0], nullptr, later[1], 2.0, other), ConfigError);
}

TEST(FusionTest, AnOccupancyPriorCountsOncePerPosition) {
  // Radio at the origin (sigma 30 m) and a Gaussian prior of sigma 30 m
  // about (60, 0): one report's posterior mean is (30, 0), sigma 21.2 m.
  RadioEvidence radio = Radio({0.0, 0.0});
  radio.log_prior = [](const Eigen::Vector2d& x) {
    return -0.5 * (x - Eigen::Vector2d(60.0, 0.0)).squaredNorm() / (30.0 * 30.0) -
           std::log(2.0 * M_PI * 30.0 * 30.0);
  };
  const FusionEstimate single = Single(&radio, nullptr);
  EXPECT_NEAR(single.position_in_enu.x(), 30.0, 3.0);
  EXPECT_NEAR(single.covariance(0, 0), 450.0, 80.0);
  // A phone at rest, 20 reports 2 s apart, each with the full radio
  // evidence: the radio counts 20 times, the prior once, so the mean is
  // 60 / 21 = 2.9 m (the prior weighed at every report would keep it at 30).
  FusionOptions options;
  options.track_radio_power = 1.0;
  options.acceleration_sigma_mps2 = 0.02;
  options.initial_speed_sigma_mps = 0.05;
  FusionFilter filter(options);
  FusionEstimate tracked;
  for (int k = 0; k < 20; ++k) tracked = filter.Update(2.0 * k, &radio, nullptr);
  std::cout << "[ measured ] single " << single.position_in_enu.x() << " m, tracked "
            << tracked.position_in_enu.x() << " m\n";
  EXPECT_NEAR(tracked.position_in_enu.x(), 60.0 / 21.0, 4.0);
}

TEST(FusionTest, TrackingRecoversAfterAJump) {
  // The phone jumps 2 km (a wrong track, or a handover to a far cell): the
  // relocation mode brings the cloud there within a few reports.
  FusionOptions options;
  FusionFilter filter(options);
  FusionEstimate e;
  for (int k = 0; k < 10; ++k) {
    const RadioEvidence radio = Radio({0.0, 0.0});
    e = filter.Update(2.0 * k, &radio, nullptr);
  }
  int k = 10;
  for (; k < 20; ++k) {
    const RadioEvidence radio = Radio({2000.0, 0.0});
    e = filter.Update(2.0 * k, &radio, nullptr);
    if ((e.position_in_enu - Eigen::Vector2d(2000.0, 0.0)).norm() < 50.0) break;
  }
  EXPECT_LE(k, 12) << "reports to recover";
}

TEST(FusionTest, LocateStepsCountsBothPassesWhenSmoothing) {
  // Three cells about the origin; a track of four reports and one report
  // alone, and two shots (one of a report, one alone) that a locator without
  // a map leaves out. Progress (LocateAll's on_step) must reach LocateSteps
  // exactly: with smoothing the backward filter steps through the track first.
  const EnuFrame frame(Geodetic{43.47, -80.54, 0.0});
  std::vector<CellRecord> cells;
  for (int i = 0; i < 3; ++i) {
    const double angle = 2.0 * M_PI * i / 3.0;
    CellRecord record;
    record.cell_id = "c" + std::to_string(i);
    record.position =
        frame.ToGeodetic(Eigen::Vector3d(800.0 * std::cos(angle), 800.0 * std::sin(angle), 0.0));
    cells.push_back(record);
  }
  const RadioSetup setup(cells, RadioModelSpec(), "cells.csv", frame.origin());
  std::vector<Report> reports;
  for (int k = 0; k < 5; ++k) {
    Report report;
    report.report_id = "r" + std::to_string(k);
    if (k < 4) {
      report.track_id = "t";
      report.time_s = 2.0 * k;
    }
    for (int i = 0; i < 3; ++i) {
      CellMeasurement cell;
      cell.cell_id = "c" + std::to_string(i);
      cell.rss_dbm = -70.0 - 5.0 * i;
      report.cells.push_back(cell);
    }
    reports.push_back(report);
  }
  std::vector<ShotRecord> shots(2);
  shots[0].image = "of-r0.jpg";
  shots[0].report_id = "r0";
  shots[1].image = "alone.jpg";
  for (const bool smoothing : {false, true}) {
    LocateOptions options;
    options.tracking = true;
    options.smoothing = smoothing;
    options.fusion.particles = 200;
    const Locator locator(&setup, nullptr, nullptr, options);
    size_t steps = 0;
    const std::vector<LocateResult> results =
        LocateAll(locator, reports, shots, {}, [&steps]() { ++steps; });
    ASSERT_EQ(results.size(), 5u);
    EXPECT_EQ(steps, LocateSteps(locator, reports, shots)) << "smoothing " << smoothing;
    EXPECT_EQ(steps, smoothing ? 9u : 5u);
  }
}

TEST(FusionTest, BadOptionsAreRefused) {
  FusionOptions options;
  options.particles = 5;
  EXPECT_THROW(FusionFilter{options}, ConfigError);
  options = FusionOptions();
  options.proposal_flat_share = 0.0;
  EXPECT_THROW(FusionFilter{options}, ConfigError);
  options = FusionOptions();
  options.correction.target_ess = 1.0;
  EXPECT_THROW(FusionFilter{options}, ConfigError);
  options = FusionOptions();
  options.decision_radius_m = -1.0;
  EXPECT_THROW(FusionFilter{options}, ConfigError);
  options = FusionOptions();
  options.decision_min_share = 1.5;
  EXPECT_THROW(FusionFilter{options}, ConfigError);
}

}  // namespace
}  // namespace bimodal
