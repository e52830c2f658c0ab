#include "shared/estimators/absolute_pose.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"
#include "tests/helpers/random.h"
#include "tools/sim/pose_problems.h"

namespace bimodal {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kFocalPx = 1000.0;

// The pinhole camera of tools/sim/pose_problems.h: f = 1000 px, principal
// point at the origin, a 75 degree square image (half width 767 px).
Camera ProblemCamera() {
  Camera camera;
  camera.width = camera.height = 1536;
  camera.fx = camera.fy = kFocalPx;
  camera.cx = camera.cy = 0.0;
  return camera;
}

PoseProblemOptions ProblemOptions(int num_points, double noise_px, double outlier_ratio) {
  PoseProblemOptions options;
  options.num_points = num_points;
  options.pixel_noise_sigma_px = noise_px;
  options.outlier_ratio = outlier_ratio;
  options.focal_length_px = kFocalPx;
  return options;
}

AbsolutePoseOptions PoseOptions() {
  AbsolutePoseOptions options;
  options.ransac.max_error = 4.0;
  options.ransac.seed = testing::TestSeed();
  return options;
}

// [omega; delta_t] with truth = {Exp(omega) R, t + delta_t} (the covariance's
// convention, absolute_pose.h).
Vector6d PoseError(const Rigid3d& truth, const Rigid3d& estimate) {
  const Eigen::AngleAxisd rotation(truth.rotation * estimate.rotation.inverse());
  Vector6d error;
  error.head<3>() = rotation.angle() * rotation.axis();
  error.tail<3>() = truth.translation - estimate.translation;
  return error;
}

double CenterError(const Rigid3d& truth, const Rigid3d& estimate) {
  return (CameraCenterInWorld(truth) - CameraCenterInWorld(estimate)).norm();
}

TEST(AbsolutePoseTest, ExactRecoveryWithBothSolversAndBothOverloads) {
  Random random = testing::TestRandom();
  const Camera camera = ProblemCamera();
  for (const P3PMethod method : {P3PMethod::kLambdaTwist, P3PMethod::kGrunert}) {
    AbsolutePoseOptions options = PoseOptions();
    options.p3p = method;
    for (int trial = 0; trial < 20; ++trial) {
      const PoseProblem problem = MakePoseProblem(ProblemOptions(30, 0.0, 0.0), &random);
      const auto result =
          EstimateAbsolutePose(camera, problem.pixels, problem.points_in_world, options);
      ASSERT_TRUE(result.success) << result.reason;
      EXPECT_EQ(result.num_inliers, 30u);
      EXPECT_LT(RotationErrorRad(problem.cam_from_world, result.cam_from_world), 1e-9);
      EXPECT_LT(RelativeTranslationError(problem.cam_from_world, result.cam_from_world), 1e-9);
      EXPECT_LT(result.rms_error_px, 1e-6);
      const auto from_bearings =
          EstimateAbsolutePose(problem.bearings, problem.points_in_world, kFocalPx, options);
      ASSERT_TRUE(from_bearings.success) << from_bearings.reason;
      EXPECT_EQ(from_bearings.num_inliers, 30u);
      EXPECT_LT(RotationErrorRad(problem.cam_from_world, from_bearings.cam_from_world), 1e-9);
      EXPECT_LT(RelativeTranslationError(problem.cam_from_world, from_bearings.cam_from_world),
                1e-9);
    }
  }
}

// Pixels through a distorted camera: the residual goes through Camera::Project.
TEST(AbsolutePoseTest, ExactRecoveryThroughDistortion) {
  Random random = testing::TestRandom();
  Camera camera = ProblemCamera();
  camera.cx = 3.0;
  camera.cy = -2.0;
  camera.distortion = {-0.1, 0.01, 1e-3, -5e-4, 0.0};
  for (int trial = 0; trial < 10; ++trial) {
    const PoseProblem problem = MakePoseProblem(ProblemOptions(40, 0.0, 0.0), &random);
    std::vector<Eigen::Vector2d> pixels;
    for (const auto& point : problem.points_in_world) {
      pixels.push_back(camera.Project(problem.cam_from_world * point));
    }
    const auto result =
        EstimateAbsolutePose(camera, pixels, problem.points_in_world, PoseOptions());
    ASSERT_TRUE(result.success) << result.reason;
    EXPECT_EQ(result.num_inliers, 40u);
    EXPECT_LT(RotationErrorRad(problem.cam_from_world, result.cam_from_world), 1e-8);
    EXPECT_LT(RelativeTranslationError(problem.cam_from_world, result.cam_from_world), 1e-8);
  }
}

// 200 correspondences, 1 px noise on the inliers, 4 px threshold. Tolerances
// from the noise: an inlier is lost when chi^2(2) > 16 (p = 3e-4), an outlier
// (uniform over the image) is accepted with p ~ pi 4^2 / 1535^2 = 2e-5; the
// pose error, whitened by the estimated covariance, is chi^2(6), below 35
// with p = 1 - 4e-6. With 50 inliers at 1-10 m, 1 px at f = 1000 is 1e-3 rad
// per point, ~1e-3 / sqrt(50) ~ 1.4e-4 rad for the pose and ~1 mm for the
// centre (at ~5 m): 1 cm and 2e-3 rad bound the worst of 10 with margin.
void ExpectRecoveryWithOutliers(double outlier_ratio, P3PMethod method, Random* random) {
  const Camera camera = ProblemCamera();
  AbsolutePoseOptions options = PoseOptions();
  options.p3p = method;
  double worst_center_m = 0.0;
  double worst_rotation_rad = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const PoseProblem problem = MakePoseProblem(ProblemOptions(200, 1.0, outlier_ratio), random);
    const auto result =
        EstimateAbsolutePose(camera, problem.pixels, problem.points_in_world, options);
    ASSERT_TRUE(result.success) << result.reason;
    ASSERT_TRUE(result.has_covariance);
    int lost = 0;
    int accepted = 0;
    for (size_t i = 0; i < problem.pixels.size(); ++i) {
      lost += !problem.is_outlier[i] && !result.inlier_mask[i];
      accepted += problem.is_outlier[i] && result.inlier_mask[i];
    }
    EXPECT_LE(lost, 2);
    EXPECT_LE(accepted, 1);
    const Vector6d error = PoseError(problem.cam_from_world, result.cam_from_world);
    EXPECT_LT(error.dot(result.covariance_6x6.ldlt().solve(error)), 35.0);
    worst_center_m =
        std::max(worst_center_m, CenterError(problem.cam_from_world, result.cam_from_world));
    worst_rotation_rad = std::max(worst_rotation_rad,
                                  RotationErrorRad(problem.cam_from_world, result.cam_from_world));
    // 1 px per axis: rms^2 ~ chi^2(2n - 6) / n, so rms ~ sqrt(2 - 6 / n) with
    // a standard deviation of about 0.7 / sqrt(n); 5 of those.
    const double n = static_cast<double>(result.num_inliers);
    EXPECT_NEAR(result.rms_error_px, std::sqrt(2.0 - 6.0 / n), 3.5 / std::sqrt(n));
  }
  EXPECT_LT(worst_center_m, 0.01);
  EXPECT_LT(worst_rotation_rad, 2e-3);
  std::printf("outliers %.0f%%: worst centre error %.4f m, worst rotation error %.5f deg\n",
              100 * outlier_ratio, worst_center_m, worst_rotation_rad * 180.0 / M_PI);
}

TEST(AbsolutePoseTest, RecoversPoseAt50PercentOutliers) {
  Random random = testing::TestRandom();
  ExpectRecoveryWithOutliers(0.5, P3PMethod::kLambdaTwist, &random);
}

TEST(AbsolutePoseTest, RecoversPoseAt75PercentOutliers) {
  Random random = testing::TestRandom();
  ExpectRecoveryWithOutliers(0.75, P3PMethod::kLambdaTwist, &random);
}

TEST(AbsolutePoseTest, RecoversPoseAt50PercentOutliersWithGrunert) {
  Random random = testing::TestRandom();
  ExpectRecoveryWithOutliers(0.5, P3PMethod::kGrunert, &random);
}

TEST(AbsolutePoseTest, CauchyLossRecoversPoseWithOutliers) {
  Random random = testing::TestRandom();
  AbsolutePoseOptions options = PoseOptions();
  options.refine_loss = RobustLoss::kCauchy;
  for (int trial = 0; trial < 5; ++trial) {
    const PoseProblem problem = MakePoseProblem(ProblemOptions(200, 1.0, 0.5), &random);
    const auto result =
        EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, options);
    ASSERT_TRUE(result.success) << result.reason;
    EXPECT_GE(result.num_inliers, 98u);
    EXPECT_LT(CenterError(problem.cam_from_world, result.cam_from_world), 0.01);
  }
}

TEST(AbsolutePoseTest, BearingOverloadRecoversPoseWithOutliers) {
  Random random = testing::TestRandom();
  for (int trial = 0; trial < 5; ++trial) {
    const PoseProblem problem = MakePoseProblem(ProblemOptions(200, 1.0, 0.5), &random);
    const auto result =
        EstimateAbsolutePose(problem.bearings, problem.points_in_world, kFocalPx, PoseOptions());
    ASSERT_TRUE(result.success) << result.reason;
    EXPECT_GE(result.num_inliers, 98u);
    EXPECT_LT(CenterError(problem.cam_from_world, result.cam_from_world), 0.01);
  }
}

// PROSAC with the inliers ranked first needs far fewer trials than RANSAC
// (75% outliers: ~2350 trials) and finds the same pose.
TEST(AbsolutePoseTest, ProsacUsesTheOrdering) {
  Random random = testing::TestRandom();
  PoseProblem problem = MakePoseProblem(ProblemOptions(200, 0.5, 0.75), &random);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  for (const bool outliers : {false, true}) {
    for (size_t i = 0; i < problem.pixels.size(); ++i) {
      if (problem.is_outlier[i] != outliers) continue;
      pixels.push_back(problem.pixels[i]);
      points.push_back(problem.points_in_world[i]);
    }
  }
  AbsolutePoseOptions options = PoseOptions();
  const auto ransac = EstimateAbsolutePose(ProblemCamera(), pixels, points, options);
  options.ransac.prosac = true;
  const auto prosac = EstimateAbsolutePose(ProblemCamera(), pixels, points, options);
  ASSERT_TRUE(ransac.success) << ransac.reason;
  ASSERT_TRUE(prosac.success) << prosac.reason;
  EXPECT_LT(prosac.num_trials * 10, ransac.num_trials);
  EXPECT_EQ(prosac.inlier_mask, ransac.inlier_mask);
  EXPECT_LT(CenterError(ransac.cam_from_world, prosac.cam_from_world), 1e-4);
}

// Ceres' refinement (analytic derivatives on the quaternion manifold) reaches
// the same optimum from a raw minimal-sample pose (LO off) as from LO's
// least-squares pose, whenever both end with the same inliers (a point near
// the threshold may go either way, and then the optima differ legitimately).
TEST(AbsolutePoseTest, RefinementConvergesFromTheMinimalSamplePose) {
  Random random = testing::TestRandom();
  int compared = 0;
  double worst_raw_ratio = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const PoseProblem problem = MakePoseProblem(ProblemOptions(100, 1.0, 0.3), &random);
    AbsolutePoseOptions options = PoseOptions();
    const auto with_lo =
        EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, options);
    options.ransac.local_optimization = false;
    const auto without_lo =
        EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, options);
    options.refine = false;
    const auto raw =
        EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, options);
    ASSERT_TRUE(with_lo.success && without_lo.success && raw.success);
    const double sigma_m = std::sqrt(with_lo.center_covariance_in_world.trace());
    worst_raw_ratio = std::max(worst_raw_ratio,
                               CenterError(with_lo.cam_from_world, raw.cam_from_world) / sigma_m);
    if (with_lo.inlier_mask != without_lo.inlier_mask) continue;
    ++compared;
    // Ceres stops at a relative cost change of 1e-6, i.e. within about
    // sqrt(1e-6 * 2n) ~ 1.5% of sigma of the optimum (n = 70 inliers).
    EXPECT_LT(CenterError(with_lo.cam_from_world, without_lo.cam_from_world), 0.03 * sigma_m);
    EXPECT_LT(RotationErrorRad(with_lo.cam_from_world, without_lo.cam_from_world), 1e-5);
  }
  EXPECT_GE(compared, 7);
  // The raw pose (fitted to four points) is off by far more than Ceres' tolerance.
  EXPECT_GT(worst_raw_ratio, 0.3);
}

// One fixed geometry (100 points, 25% outliers at fixed indices), 500 draws
// of 1 px noise. The covariance's diagonal (sigma estimated from each fit's
// inliers), averaged over the draws, should match the spread of the
// estimated camera centres.
TEST(AbsolutePoseTest, CovarianceIsCalibrated) {
  Random random = testing::TestRandom();
  const PoseProblem geometry = MakePoseProblem(ProblemOptions(100, 0.0, 0.25), &random);
  const Camera camera = ProblemCamera();
  const AbsolutePoseOptions options = PoseOptions();
  constexpr int kTrials = 500;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  Eigen::Vector3d predicted_variance = Eigen::Vector3d::Zero();
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<Eigen::Vector2d> pixels = geometry.pixels;  // outliers stay as generated
    for (size_t i = 0; i < pixels.size(); ++i) {
      if (geometry.is_outlier[i]) continue;
      pixels[i] += Eigen::Vector2d(random.Normal(0.0, 1.0), random.Normal(0.0, 1.0));
    }
    const auto result = EstimateAbsolutePose(camera, pixels, geometry.points_in_world, options);
    ASSERT_TRUE(result.success) << result.reason;
    ASSERT_TRUE(result.has_covariance);
    const Eigen::Vector3d center = CameraCenterInWorld(result.cam_from_world);
    sum += center;
    outer += center * center.transpose();
    predicted_variance += result.center_covariance_in_world.diagonal();
  }
  const Eigen::Vector3d mean = sum / kTrials;
  const Eigen::Matrix3d scatter = (outer - kTrials * mean * mean.transpose()) / (kTrials - 1);
  predicted_variance /= kTrials;
  for (int axis = 0; axis < 3; ++axis) {
    const double ratio = std::sqrt(scatter(axis, axis) / predicted_variance(axis));
    std::printf("axis %d: std %.5f m, sqrt(covariance) %.5f m, ratio %.3f\n", axis,
                std::sqrt(scatter(axis, axis)), std::sqrt(predicted_variance(axis)), ratio);
    EXPECT_GT(ratio, 0.7) << axis;
    EXPECT_LT(ratio, 1.3) << axis;
  }
  // No bias beyond the spread of the mean (5 standard errors).
  const Eigen::Vector3d bias = mean - CameraCenterInWorld(geometry.cam_from_world);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(std::abs(bias(axis)), 5.0 * std::sqrt(scatter(axis, axis) / kTrials)) << axis;
  }
}

// A given sigma replaces the estimated one: the covariance scales with sigma^2.
TEST(AbsolutePoseTest, GivenSigmaScalesTheCovariance) {
  Random random = testing::TestRandom();
  const PoseProblem problem = MakePoseProblem(ProblemOptions(50, 0.5, 0.0), &random);
  AbsolutePoseOptions options = PoseOptions();
  options.pixel_sigma_px = 1.0;
  const auto one =
      EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, options);
  options.pixel_sigma_px = 2.0;
  const auto two =
      EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, options);
  ASSERT_TRUE(one.success && two.success);
  EXPECT_DOUBLE_EQ(two.sigma_px, 2.0);
  EXPECT_LT((two.covariance_6x6 - 4.0 * one.covariance_6x6).norm(),
            1e-9 * one.covariance_6x6.norm());
  options.estimate_covariance = false;
  const auto none =
      EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, options);
  ASSERT_TRUE(none.success);
  EXPECT_FALSE(none.has_covariance);
}

// Points mirrored through the camera centre project to the same pixels but lie
// behind the camera: they must be outliers.
TEST(AbsolutePoseTest, PointsBehindTheCameraAreOutliers) {
  Random random = testing::TestRandom();
  PoseProblem problem = MakePoseProblem(ProblemOptions(100, 0.5, 0.0), &random);
  const Eigen::Vector3d center = CameraCenterInWorld(problem.cam_from_world);
  for (size_t i = 0; i < problem.points_in_world.size(); i += 3) {
    problem.points_in_world[i] = 2.0 * center - problem.points_in_world[i];
  }
  const auto result =
      EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, PoseOptions());
  ASSERT_TRUE(result.success) << result.reason;
  for (size_t i = 0; i < problem.points_in_world.size(); i += 3) {
    EXPECT_FALSE(result.inlier_mask[i]) << i;
  }
  EXPECT_LT(CenterError(problem.cam_from_world, result.cam_from_world), 0.1);
}

TEST(AbsolutePoseTest, DegenerateInputIsUnsuccessfulWithAReason) {
  Random random = testing::TestRandom();
  const Camera camera = ProblemCamera();
  const PoseProblem problem = MakePoseProblem(ProblemOptions(3, 0.0, 0.0), &random);
  const auto three =
      EstimateAbsolutePose(camera, problem.pixels, problem.points_in_world, PoseOptions());
  EXPECT_FALSE(three.success);
  EXPECT_THAT(three.reason, ::testing::HasSubstr("too few"));
  EXPECT_EQ(three.inlier_mask.size(), 3u);

  // World points on one line (seen by a camera that looks at it).
  const Rigid3d cam_from_world(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 5));
  std::vector<Eigen::Vector3d> line;
  std::vector<Eigen::Vector2d> pixels;
  for (int i = 0; i < 20; ++i) {
    line.emplace_back(0.1 * i - 1.0, 0.05 * i, 0.02 * i);
    pixels.push_back(camera.Project(cam_from_world * line.back()));
  }
  const auto collinear = EstimateAbsolutePose(camera, pixels, line, PoseOptions());
  EXPECT_FALSE(collinear.success);
  EXPECT_THAT(collinear.reason, ::testing::HasSubstr("collinear"));

  // Every correspondence an outlier: no pose explains more than its sample.
  const PoseProblem noise = MakePoseProblem(ProblemOptions(60, 0.0, 1.0), &random);
  AbsolutePoseOptions options = PoseOptions();
  options.ransac.max_trials = 2000;
  const auto random_pixels =
      EstimateAbsolutePose(camera, noise.pixels, noise.points_in_world, options);
  EXPECT_FALSE(random_pixels.success);
  EXPECT_THAT(random_pixels.reason, ::testing::HasSubstr("no consensus"));
  EXPECT_EQ(random_pixels.num_trials, 2000);
}

// A shot whose camera has k1 = -0.05 and a focal length 3% longer than the
// prior's, posed with the prior's pinhole: the refinement recovers both. 200
// points at 1-10 m, 0.5 px noise, the 75-degree image of ProblemCamera
// (barrel distortion moves its corners by up to 23 px, so RANSAC's threshold
// is 30 px here). Tolerances: the estimates within 5 of their posterior
// sigmas (and k1 within 0.005, the focal length within 0.5%); the centre
// error whitened by the marginal covariance is chi^2(3), below 16.3 with
// p = 0.999; the refined centre at least 5 times nearer than the pinhole's.
TEST(AbsolutePoseTest, RefinePoseAndIntrinsicsRecoversK1AndTheFocalLength) {
  Random random = testing::TestRandom();
  Camera truth = ProblemCamera();
  truth.fx = truth.fy = 1.03 * kFocalPx;
  truth.distortion = {-0.05, 0.0, 0.0, 0.0};
  AbsolutePoseOptions options = PoseOptions();
  options.ransac.max_error = 30.0;
  IntrinsicsPrior prior;
  prior.focal_sigma = 0.05;
  prior.k1_sigma = 0.1;
  for (int trial = 0; trial < 5; ++trial) {
    const PoseProblem problem = MakePoseProblem(ProblemOptions(200, 0.0, 0.0), &random);
    std::vector<Eigen::Vector2d> pixels;
    for (const Eigen::Vector3d& point : problem.points_in_world) {
      pixels.emplace_back(truth.Project(problem.cam_from_world * point) +
                          Eigen::Vector2d(random.Normal(0.0, 0.5), random.Normal(0.0, 0.5)));
    }
    AbsolutePoseResult result =
        EstimateAbsolutePose(ProblemCamera(), pixels, problem.points_in_world, options);
    ASSERT_TRUE(result.success) << result.reason;
    const double pinhole_error = CenterError(problem.cam_from_world, result.cam_from_world);
    const RefinedIntrinsics refined = RefinePoseAndIntrinsics(
        ProblemCamera(), pixels, problem.points_in_world, prior, options, &result);
    ASSERT_TRUE(refined.refined);
    ASSERT_TRUE(result.has_covariance);
    EXPECT_EQ(result.num_inliers, 200u);
    EXPECT_NEAR(refined.camera.distortion[0], -0.05, std::min(0.005, 5.0 * refined.k1_sigma));
    EXPECT_NEAR(refined.focal_scale, 1.03, std::min(0.005 * 1.03, 5.0 * refined.focal_sigma));
    EXPECT_NEAR(result.rms_error_px, 0.5 * std::sqrt(2.0), 0.15);
    const Eigen::Vector3d error =
        CameraCenterInWorld(result.cam_from_world) - CameraCenterInWorld(problem.cam_from_world);
    EXPECT_LT(error.dot(result.center_covariance_in_world.ldlt().solve(error)), 16.3);
    EXPECT_LT(5.0 * error.norm(), pinhole_error);
    std::printf(
        "trial %d: k1 %.4f (sigma %.4f), focal x %.4f (sigma %.4f), centre error %.4f m "
        "(pinhole %.4f m)\n",
        trial, refined.camera.distortion[0], refined.k1_sigma, refined.focal_scale,
        refined.focal_sigma, error.norm(), pinhole_error);
  }
}

// A held focal length (sigma 0) stays as given. With one pixel sigma, each
// parameter freed widens the pose's marginal covariance: pose alone <= with
// k1 <= with k1 and the focal length (which trades with depth).
TEST(AbsolutePoseTest, RefinePoseAndIntrinsicsHoldsAZeroSigmaFocalLength) {
  Random random = testing::TestRandom();
  const PoseProblem problem = MakePoseProblem(ProblemOptions(100, 0.5, 0.0), &random);
  AbsolutePoseOptions options = PoseOptions();
  options.pixel_sigma_px = 0.5;  // one sigma for all three, so that the covariances compare
  const AbsolutePoseResult posed =
      EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, options);
  ASSERT_TRUE(posed.success) << posed.reason;
  IntrinsicsPrior prior;
  prior.focal_sigma = 0.0;
  AbsolutePoseResult held = posed;
  const RefinedIntrinsics k1_only = RefinePoseAndIntrinsics(
      ProblemCamera(), problem.pixels, problem.points_in_world, prior, options, &held);
  ASSERT_TRUE(k1_only.refined);
  EXPECT_EQ(k1_only.camera.fx, kFocalPx);
  EXPECT_EQ(k1_only.focal_sigma, 0.0);
  EXPECT_LT(std::abs(k1_only.camera.distortion[0]), 5.0 * k1_only.k1_sigma);
  prior.focal_sigma = 0.1;
  AbsolutePoseResult free = posed;
  const RefinedIntrinsics both = RefinePoseAndIntrinsics(
      ProblemCamera(), problem.pixels, problem.points_in_world, prior, options, &free);
  ASSERT_TRUE(both.refined);
  EXPECT_GT(free.center_covariance_in_world.trace(), held.center_covariance_in_world.trace());
  EXPECT_GE(held.center_covariance_in_world.trace(), posed.center_covariance_in_world.trace());
}

// An unsuccessful pose, too few inliers or a bad prior: nothing changes, or ConfigError.
TEST(AbsolutePoseTest, RefinePoseAndIntrinsicsLeavesAFailureAlone) {
  Random random = testing::TestRandom();
  const PoseProblem problem = MakePoseProblem(ProblemOptions(20, 0.5, 0.0), &random);
  AbsolutePoseResult failed;
  failed.inlier_mask.assign(problem.pixels.size(), 1);
  failed.num_inliers = problem.pixels.size();
  const RefinedIntrinsics none = RefinePoseAndIntrinsics(
      ProblemCamera(), problem.pixels, problem.points_in_world, {}, PoseOptions(), &failed);
  EXPECT_FALSE(none.refined);
  EXPECT_FALSE(failed.has_covariance);
  EXPECT_EQ(none.camera.fx, kFocalPx);
  AbsolutePoseResult few =
      EstimateAbsolutePose(ProblemCamera(), problem.pixels, problem.points_in_world, PoseOptions());
  ASSERT_TRUE(few.success);
  few.num_inliers = 7;
  const Rigid3d before = few.cam_from_world;
  EXPECT_FALSE(RefinePoseAndIntrinsics(ProblemCamera(), problem.pixels, problem.points_in_world, {},
                                       PoseOptions(), &few)
                   .refined);
  EXPECT_EQ(few.cam_from_world.translation, before.translation);
  const auto expect_error = [](auto change, const char* field) {
    testing::ExpectCheckFails<IntrinsicsPrior>(change, field);
  };
  expect_error([](IntrinsicsPrior& o) { o.focal_sigma = -0.1; }, "focal_sigma");
  expect_error([](IntrinsicsPrior& o) { o.k1_sigma = 0.0; }, "k1_sigma");
  expect_error([](IntrinsicsPrior& o) { o.max_rounds = 0; }, "max_rounds");
}

TEST(AbsolutePoseTest, BadInputAndOptionsThrow) {
  const Camera camera = ProblemCamera();
  const std::vector<Eigen::Vector2d> pixels(5, Eigen::Vector2d::Zero());
  const std::vector<Eigen::Vector3d> points(6, Eigen::Vector3d::Ones());
  EXPECT_THROW(EstimateAbsolutePose(camera, pixels, points, PoseOptions()), std::invalid_argument);
  EXPECT_THROW(EstimateAbsolutePose(points, points, 0.0, PoseOptions()), std::invalid_argument);
  EXPECT_NO_THROW(AbsolutePoseOptions().Check());
  const auto expect_error = [](auto change, const char* field) {
    testing::ExpectCheckFails<AbsolutePoseOptions>(change, field);
  };
  expect_error([](AbsolutePoseOptions& o) { o.min_num_inliers = 3; }, "min_num_inliers");
  expect_error([](AbsolutePoseOptions& o) { o.refine_loss_scale_px = 0.0; },
               "refine_loss_scale_px");
  expect_error([](AbsolutePoseOptions& o) { o.refine_max_iterations = 0; },
               "refine_max_iterations");
  expect_error([](AbsolutePoseOptions& o) { o.pixel_sigma_px = -1.0; }, "pixel_sigma_px");
  expect_error([](AbsolutePoseOptions& o) { o.ransac.max_error = -4.0; }, "max_error");
  AbsolutePoseOptions bad;
  bad.ransac.confidence = 1.5;
  EXPECT_THROW(EstimateAbsolutePose(camera, pixels, std::vector<Eigen::Vector3d>(5), bad),
               ConfigError);
}

}  // namespace
}  // namespace bimodal
