// Bundle adjustment on the synthetic street (tests/helpers/synthetic_scene.h):
// the true scene seen with Gaussian pixel noise of sigma = 0.5 px, poses and
// points perturbed (~5 px each), then adjusted.
//
// Tolerances. "Converges" is checked against the adjustment started from the
// truth (the same optimum, up to the gauge's similarity), to what the solver's
// function tolerance leaves. The optimum itself: the sum of squared residuals
// over N observations (2N components) is sigma^2 chi-square with 2N - P
// degrees of freedom, P = 3 M + 6 K - 7 (M points, K images, 7 for the gauge),
// so the RMS per observation is sigma sqrt((2N - P) / N), with a relative
// standard deviation of 1 / sqrt(2 (2N - P)); 5 of those are allowed (the
// robust loss makes the optimum a little worse than least squares). Camera
// centres: a facade point at Z = 10 m seen over a b = 5 m baseline with
// f = 500 px has a depth error of Z^2 sigma / (f b) = 2 cm, and the cameras,
// tied to the points, share errors of that order; 4 cm is allowed after a
// similarity alignment (measured: 10-20 mm).
#include "mapper/bundle_adjustment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "shared/geometry/sim3.h"
#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"
#include "tests/helpers/random.h"
#include "tests/helpers/synthetic_scene.h"

namespace bimodal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNoisePx = 0.5;
constexpr double kCentreToleranceM = 0.04;
constexpr double kConvergenceToleranceM = 1e-4;

// A reconstruction of a synthetic scene: one registered image per camera at
// its true pose, the observations as keypoints, every point seen twice or
// more at its true position.
struct Problem {
  testing::SyntheticScene truth;
  Reconstruction reconstruction;
  std::vector<size_t> truth_of_point;      // by point id
  std::vector<std::vector<char>> outlier;  // per image, per keypoint
};

Problem MakeProblem(const testing::SyntheticScene& scene) {
  Problem problem;
  problem.truth = scene;
  Reconstruction& r = problem.reconstruction;
  r.camera = scene.camera;
  r.images.resize(scene.cam_from_world.size());
  problem.outlier.resize(scene.cam_from_world.size());
  std::vector<std::vector<ImageObservation>> tracks(scene.points_in_world.size());
  for (const testing::SyntheticObservation& o : scene.observations) {
    ReconstructionImage& image = r.images[static_cast<size_t>(o.camera_index)];
    tracks[static_cast<size_t>(o.point_index)].push_back(
        {o.camera_index, static_cast<int>(image.features.keypoints.size())});
    image.features.keypoints.push_back(
        {static_cast<float>(o.pixel.x()), static_cast<float>(o.pixel.y()), 2.0f, 0.0f});
    image.point_of_keypoint.push_back(kNoPoint);
    problem.outlier[static_cast<size_t>(o.camera_index)].push_back(o.outlier ? 1 : 0);
  }
  for (size_t i = 0; i < r.images.size(); ++i) {
    r.images[i].frame = static_cast<int>(i);
    r.images[i].name = "frame-" + std::to_string(i);
    r.images[i].registered = true;
    r.images[i].cam_from_world = scene.cam_from_world[i];
  }
  for (size_t j = 0; j < tracks.size(); ++j) {
    if (tracks[j].size() < 2) continue;
    r.AddPoint(scene.points_in_world[j], tracks[j]);
    problem.truth_of_point.push_back(j);
  }
  return problem;
}

testing::SyntheticSceneOptions StreetOptions(int cameras, double outlier_ratio = 0.0) {
  testing::SyntheticSceneOptions options;
  options.num_cameras = cameras;
  options.num_points = 300;
  options.pixel_noise_sigma_px = kNoisePx;
  options.outlier_ratio = outlier_ratio;
  options.seed = testing::TestSeed(1);
  return options;
}

Eigen::Quaterniond SmallRotation(Random* random, double sigma_rad) {
  const Eigen::Vector3d axis_angle(random->Normal(0, sigma_rad), random->Normal(0, sigma_rad),
                                   random->Normal(0, sigma_rad));
  if (axis_angle.norm() == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()));
}

// Rotations by ~0.6 degrees, centres and points by ~0.1 m (5 px or so each).
void Perturb(const std::vector<int>& images, bool points, Random* random, Reconstruction* r) {
  for (const int i : images) {
    Rigid3d& pose = r->images[static_cast<size_t>(i)].cam_from_world;
    const Eigen::Vector3d centre =
        CameraCenterInWorld(pose) +
        Eigen::Vector3d(random->Normal(0, 0.1), random->Normal(0, 0.1), random->Normal(0, 0.1));
    pose.rotation = (SmallRotation(random, 0.01) * pose.rotation).normalized();
    pose.translation = -(pose.rotation * centre);
  }
  if (!points) return;
  for (auto& [id, point] : r->points) {
    point.position +=
        Eigen::Vector3d(random->Normal(0, 0.1), random->Normal(0, 0.1), random->Normal(0, 0.1));
  }
}

std::vector<int> AllImages(const Reconstruction& r) {
  std::vector<int> images(r.images.size());
  for (size_t i = 0; i < images.size(); ++i) images[i] = static_cast<int>(i);
  return images;
}

std::vector<Eigen::Vector3d> Centres(const std::vector<Rigid3d>& poses) {
  std::vector<Eigen::Vector3d> centres;
  for (const Rigid3d& pose : poses) centres.push_back(CameraCenterInWorld(pose));
  return centres;
}

std::vector<Rigid3d> Poses(const Reconstruction& r) {
  std::vector<Rigid3d> poses;
  for (const ReconstructionImage& image : r.images) poses.push_back(image.cam_from_world);
  return poses;
}

// Largest centre error after the least-squares similarity onto `truth`.
double AlignedCentreError(const std::vector<Eigen::Vector3d>& estimated,
                          const std::vector<Eigen::Vector3d>& truth) {
  const std::optional<Sim3d> truth_from_estimate = EstimateSim3(estimated, truth);
  if (!truth_from_estimate) return std::numeric_limits<double>::infinity();
  double error = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) {
    error = std::max(error, (*truth_from_estimate * estimated[i] - truth[i]).norm());
  }
  return error;
}

// The expected RMS at the optimum and its relative standard deviation (top).
struct ExpectedRms {
  double rms_px;
  double relative_sd;
};

ExpectedRms Expected(const Reconstruction& r, int observations, double sigma) {
  const double dof = 2.0 * observations - (3.0 * static_cast<double>(r.points.size()) +
                                           6.0 * static_cast<double>(r.images.size()) - 7.0);
  return {sigma * std::sqrt(dof / observations), 1.0 / std::sqrt(2.0 * dof)};
}

// RMS reprojection error over the observations that are not outliers.
double InlierRms(const Problem& problem, int* count) {
  double sum = 0.0;
  *count = 0;
  for (const auto& [id, point] : problem.reconstruction.points) {
    for (const ImageObservation& o : point.track) {
      if (problem.outlier[static_cast<size_t>(o.image)][static_cast<size_t>(o.keypoint)]) continue;
      const double e = problem.reconstruction.ReprojectionError(point, o);
      sum += e * e;
      ++*count;
    }
  }
  return std::sqrt(sum / *count);
}

void ExpectSamePose(const Rigid3d& a, const Rigid3d& b) {
  EXPECT_TRUE(a.rotation.coeffs() == b.rotation.coeffs());
  EXPECT_TRUE(a.translation == b.translation);
}

// The adjustment from the perturbed start reaches the optimum of the one from
// the truth (the same up to the gauge, a similarity), and that optimum has the
// RMS and the centre errors the noise allows.
TEST(BundleAdjustmentTest, ConvergesToTheNoiseLevel) {
  Random random = testing::TestRandom();
  Problem problem = MakeProblem(testing::MakeSyntheticScene(StreetOptions(10)));
  Problem from_truth = problem;
  Reconstruction& r = problem.reconstruction;
  Perturb(AllImages(r), true, &random, &r);
  const Rigid3d first = r.images[0].cam_from_world;
  const double baseline =
      (CameraCenterInWorld(r.images[1].cam_from_world) - CameraCenterInWorld(first)).norm();

  const BundleAdjustmentSummary summary = BundleAdjust(&r, {}, BundleAdjustmentOptions());
  ASSERT_TRUE(summary.success) << summary.message;
  const BundleAdjustmentSummary reference =
      BundleAdjust(&from_truth.reconstruction, {}, BundleAdjustmentOptions());
  ASSERT_TRUE(reference.success) << reference.message;
  const ExpectedRms expected = Expected(r, summary.residuals, kNoisePx);
  std::printf(
      "observations %d, RMS %.3f -> %.4f px (from the truth %.4f; expected %.4f +- %.4f), "
      "%d iterations\n",
      summary.residuals, summary.initial_rms_px, summary.final_rms_px, reference.final_rms_px,
      expected.rms_px, expected.rms_px * expected.relative_sd, summary.iterations);
  EXPECT_GT(summary.initial_rms_px, 10.0 * kNoisePx);
  EXPECT_NEAR(summary.final_rms_px, reference.final_rms_px, 1e-4 * reference.final_rms_px);
  EXPECT_NEAR(summary.final_rms_px, expected.rms_px, 5.0 * expected.relative_sd * expected.rms_px);
  const double convergence_error =
      AlignedCentreError(Centres(Poses(r)), Centres(Poses(from_truth.reconstruction)));
  const double centre_error =
      AlignedCentreError(Centres(Poses(r)), Centres(problem.truth.cam_from_world));
  std::printf(
      "largest centre error after alignment: %.4f mm to the optimum, %.2f mm to the truth\n",
      1e3 * convergence_error, 1e3 * centre_error);
  EXPECT_LT(convergence_error, kConvergenceToleranceM);
  EXPECT_LT(centre_error, kCentreToleranceM);

  // The gauge: the first image exactly in place, its distance to the second kept.
  ExpectSamePose(r.images[0].cam_from_world, first);
  EXPECT_NEAR((CameraCenterInWorld(r.images[1].cam_from_world) - CameraCenterInWorld(first)).norm(),
              baseline, 1e-12 * baseline);
  for (const auto& [id, point] : r.points) {
    ASSERT_GE(point.mean_error_px, 0.0);
    ASSERT_LT(point.mean_error_px, 10.0 * kNoisePx);
  }
}

TEST(BundleAdjustmentTest, CauchyLossResistsOutliers) {
  Random random = testing::TestRandom();
  Problem problem = MakeProblem(testing::MakeSyntheticScene(StreetOptions(10, 0.1)));
  Reconstruction& r = problem.reconstruction;
  Perturb(AllImages(r), true, &random, &r);

  BundleAdjustmentOptions options;
  options.loss = RobustLoss::kCauchy;
  const BundleAdjustmentSummary summary = BundleAdjust(&r, {}, options);
  ASSERT_TRUE(summary.success) << summary.message;
  // Over the inliers alone as if they were all there is (the outliers take up
  // a few more degrees of freedom, a bias well inside the tolerance).
  int inliers = 0;
  const double inlier_rms = InlierRms(problem, &inliers);
  const ExpectedRms expected = Expected(r, inliers, kNoisePx);
  std::printf("RMS over all %.2f px, over the %d inliers %.4f px (expected %.4f), %d iterations\n",
              summary.final_rms_px, inliers, inlier_rms, expected.rms_px, summary.iterations);
  EXPECT_NEAR(inlier_rms, expected.rms_px, 5.0 * expected.relative_sd * expected.rms_px);
  const double centre_error =
      AlignedCentreError(Centres(Poses(r)), Centres(problem.truth.cam_from_world));
  std::printf("largest centre error after alignment: %.2f mm\n", 1e3 * centre_error);
  EXPECT_LT(centre_error, kCentreToleranceM);
}

// The scene seen again through `camera` with pixel noise, after its poses
// changed.
void Reproject(const Camera& camera, Random* random, testing::SyntheticScene* scene) {
  scene->camera = camera;
  scene->observations.clear();
  for (size_t i = 0; i < scene->cam_from_world.size(); ++i) {
    const Rigid3d& pose = scene->cam_from_world[i];
    for (size_t j = 0; j < scene->points_in_world.size(); ++j) {
      const Eigen::Vector3d in_cam = pose * scene->points_in_world[j];
      // In front and well inside the distortion's monotonic range.
      if (in_cam.z() < 0.1 || in_cam.head<2>().squaredNorm() > 1.2 * in_cam.z() * in_cam.z()) {
        continue;
      }
      const Eigen::Vector2d pixel =
          camera.Project(in_cam) +
          Eigen::Vector2d(random->Normal(0, kNoisePx), random->Normal(0, kNoisePx));
      if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > camera.width - 1 ||
          pixel.y() > camera.height - 1) {
        continue;
      }
      scene->observations.push_back({static_cast<int>(i), static_cast<int>(j), pixel, false});
    }
  }
}

// Every camera of `scene` turned by `yaw_rad` about the vertical (its own
// y axis: the cameras are upright) and by `pitch_rad` about its x axis.
void Turn(size_t image, double yaw_rad, double pitch_rad, testing::SyntheticScene* scene) {
  Rigid3d& pose = scene->cam_from_world[image];
  const Eigen::Vector3d centre = CameraCenterInWorld(pose);
  pose.rotation = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()) * pose.rotation;
  pose.translation = -(pose.rotation * centre);
}

// Cameras of the street yawed and pitched by up to ~10 degrees and the scene
// seen again through `camera` with noise: with every rotation equal the focal
// length trades exactly against depth (z -> s z, f -> s f), so the intrinsics
// need rotations that differ.
testing::SyntheticScene TurnedStreet(const Camera& camera, Random* random) {
  testing::SyntheticSceneOptions options = StreetOptions(10);
  options.pixel_noise_sigma_px = 0.0;
  testing::SyntheticScene scene = testing::MakeSyntheticScene(options);
  for (size_t i = 0; i < scene.cam_from_world.size(); ++i) {
    const double yaw = (i % 2 == 0 ? 1.0 : -1.0) * random->Uniform(0.1, 0.35);
    Turn(i, yaw, random->Uniform(-0.15, 0.15), &scene);
  }
  Reproject(camera, random, &scene);
  return scene;
}

// A 5% focal error and no distortion model at the start: the adjustment
// gives the camera k1 k2 (p1 p2 held at zero) and reaches the optimum of the
// one started from the true focal length and poses; that optimum is within 1%
// of the true focal length and 0.01 of k1 (over six seeds they were within
// 0.35% and 0.003).
TEST(BundleAdjustmentTest, RecoversFocalLengthAndDistortion) {
  Random random = testing::TestRandom();
  Camera truth = testing::DefaultSyntheticCamera();
  truth.fy = 1.01 * truth.fx;  // the aspect ratio is kept
  truth.distortion = {-0.12, 0.0, 0.0, 0.0};
  Problem problem = MakeProblem(TurnedStreet(truth, &random));
  Reconstruction& r = problem.reconstruction;
  r.refine_camera = true;
  r.camera.distortion.clear();
  Problem from_truth = problem;
  r.camera.fx *= 1.05;
  r.camera.fy *= 1.05;
  Perturb(AllImages(r), true, &random, &r);

  const BundleAdjustmentSummary summary = BundleAdjust(&r, {}, BundleAdjustmentOptions());
  ASSERT_TRUE(summary.success) << summary.message;
  const BundleAdjustmentSummary reference =
      BundleAdjust(&from_truth.reconstruction, {}, BundleAdjustmentOptions());
  ASSERT_TRUE(reference.success) << reference.message;
  const Camera& optimum = from_truth.reconstruction.camera;
  std::printf(
      "RMS %.3f -> %.4f px, fx %.4f (from the truth %.4f, truth %.2f), k1 %.5f (%.5f), "
      "k2 %.5f, %d iterations\n",
      summary.initial_rms_px, summary.final_rms_px, r.camera.fx, optimum.fx, truth.fx,
      r.camera.distortion.at(0), optimum.distortion.at(0), r.camera.distortion.at(1),
      summary.iterations);
  EXPECT_LT(summary.final_rms_px, 1.1 * kNoisePx * std::sqrt(2.0));
  EXPECT_NEAR(r.camera.fx, optimum.fx, 0.01);
  ASSERT_EQ(r.camera.distortion.size(), 4u);
  EXPECT_NEAR(r.camera.distortion[0], optimum.distortion.at(0), 1e-4);
  EXPECT_NEAR(optimum.fx, truth.fx, 0.01 * truth.fx);
  EXPECT_NEAR(optimum.distortion.at(0), truth.distortion[0], 0.01);
  EXPECT_DOUBLE_EQ(r.camera.fy / r.camera.fx, truth.fy / truth.fx);
  EXPECT_EQ(r.camera.cx, truth.cx);  // the principal point is not refined by default
  EXPECT_EQ(r.camera.cy, truth.cy);
  EXPECT_EQ(r.camera.distortion[2], 0.0);  // p1, p2 held
  EXPECT_EQ(r.camera.distortion[3], 0.0);
}

TEST(BundleAdjustmentTest, LocalAdjustmentMovesOnlyTheVariableImages) {
  Random random = testing::TestRandom();
  Problem problem = MakeProblem(testing::MakeSyntheticScene(StreetOptions(12)));
  Reconstruction& r = problem.reconstruction;
  const std::vector<int> variable = {1, 2, 3};
  Perturb(variable, false, &random, &r);
  const Reconstruction before = r;

  const BundleAdjustmentSummary summary = BundleAdjust(&r, variable, BundleAdjustmentOptions());
  ASSERT_TRUE(summary.success) << summary.message;
  std::printf("local: RMS %.3f -> %.4f px over %d observations\n", summary.initial_rms_px,
              summary.final_rms_px, summary.residuals);
  EXPECT_LT(summary.final_rms_px, 1.1 * kNoisePx * std::sqrt(2.0));
  for (size_t i = 0; i < r.images.size(); ++i) {
    const bool is_variable =
        std::find(variable.begin(), variable.end(), static_cast<int>(i)) != variable.end();
    const Rigid3d& pose = r.images[i].cam_from_world;
    if (!is_variable) {
      ExpectSamePose(pose, before.images[i].cam_from_world);
      continue;
    }
    // The fixed images hold the true gauge: no alignment needed.
    const double error =
        (CameraCenterInWorld(pose) - CameraCenterInWorld(problem.truth.cam_from_world[i])).norm();
    std::printf("variable image %zu: centre error %.2f mm\n", i, 1e3 * error);
    EXPECT_LT(error, kCentreToleranceM);
  }
  int untouched = 0;
  for (const auto& [id, point] : r.points) {
    const ReconstructionPoint& old = before.points.at(id);
    const bool seen = std::any_of(point.track.begin(), point.track.end(), [&](const auto& o) {
      return std::find(variable.begin(), variable.end(), o.image) != variable.end();
    });
    if (seen) {
      EXPECT_GE(point.mean_error_px, 0.0);
      continue;
    }
    ++untouched;
    EXPECT_TRUE(point.position == old.position);
    EXPECT_EQ(point.mean_error_px, old.mean_error_px);
  }
  EXPECT_GT(untouched, 0);  // some points are out of the variable images' view
}

// A single fixed image leaves the scale about its centre free: it is held by
// the distance from the fixed image to the first variable one.
TEST(BundleAdjustmentTest, OneFixedImageHoldsTheScaleThroughTheNextImage) {
  Random random = testing::TestRandom();
  Problem problem = MakeProblem(testing::MakeSyntheticScene(StreetOptions(6)));
  Reconstruction& r = problem.reconstruction;
  const std::vector<int> variable = {1, 2, 3, 4, 5};
  Perturb(variable, true, &random, &r);
  const Rigid3d fixed = r.images[0].cam_from_world;
  const double distance =
      (CameraCenterInWorld(r.images[1].cam_from_world) - CameraCenterInWorld(fixed)).norm();

  const BundleAdjustmentSummary summary = BundleAdjust(&r, variable, BundleAdjustmentOptions());
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_LT(summary.final_rms_px, 1.1 * kNoisePx * std::sqrt(2.0));
  ExpectSamePose(r.images[0].cam_from_world, fixed);
  EXPECT_NEAR((CameraCenterInWorld(r.images[1].cam_from_world) - CameraCenterInWorld(fixed)).norm(),
              distance, 1e-12 * distance);
}

// Priors on all n images with per-axis noise (sigma_h, sigma_h, sigma_v): the
// least-squares similarity they fix errs at the centres' centroid by
// sigma_axis / sqrt(n) per axis (4 standard deviations allowed), and the
// fitted centres by an RMS of about s sqrt(7 / n), s^2 the mean per-axis
// variance (2x allowed; see geo_register_test.cc). A prior 40 m off
// (~60 sigma) acts through the Huber loss like one 3 sigma off.
TEST(BundleAdjustmentTest, PriorsFixTheGaugeAndResistAWrongOne) {
  Random random = testing::TestRandom();
  testing::SyntheticSceneOptions scene_options = StreetOptions(12);
  scene_options.camera_spacing_m = 2.0;
  Problem problem = MakeProblem(testing::MakeSyntheticScene(scene_options));
  Reconstruction& r = problem.reconstruction;
  const double sigma_h = 0.5, sigma_v = 1.0;
  const int n = static_cast<int>(r.images.size());
  for (int i = 0; i < n; ++i) {
    ReconstructionImage& image = r.images[static_cast<size_t>(i)];
    image.prior_center = CameraCenterInWorld(problem.truth.cam_from_world[static_cast<size_t>(i)]) +
                         Eigen::Vector3d(random.Normal(0, sigma_h), random.Normal(0, sigma_h),
                                         random.Normal(0, sigma_v));
    image.prior_sigma_horizontal_m = sigma_h;
    image.prior_sigma_vertical_m = sigma_v;
  }
  Perturb(AllImages(r), true, &random, &r);
  // The whole model 2 m off: only the priors can bring it back.
  const Sim3d shift{1.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d(1.5, -1.0, 1.0)};
  for (ReconstructionImage& image : r.images)
    image.cam_from_world = shift.TransformPose(image.cam_from_world);
  for (auto& [id, point] : r.points) point.position = shift * point.position;
  Reconstruction with_wrong_prior = r;
  const Eigen::Vector3d wrong(30.0, -20.0, 15.0);
  *with_wrong_prior.images[5].prior_center += wrong;

  BundleAdjustmentOptions options;
  options.use_priors = true;
  const double s = std::sqrt((2.0 * sigma_h * sigma_h + sigma_v * sigma_v) / 3.0);
  const double rms_bound = 2.0 * s * std::sqrt(7.0 / n);
  for (Reconstruction* model : {&r, &with_wrong_prior}) {
    const BundleAdjustmentSummary summary = BundleAdjust(model, {}, options);
    ASSERT_TRUE(summary.success) << summary.message;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d error =
          CameraCenterInWorld(model->images[static_cast<size_t>(i)].cam_from_world) -
          CameraCenterInWorld(problem.truth.cam_from_world[static_cast<size_t>(i)]);
      mean += error / n;
      sum2 += error.squaredNorm();
    }
    const double rms = std::sqrt(sum2 / n);
    std::printf(
        "%s: RMS %.4f px, centroid error %.3f %.3f %.3f m, centre RMS %.3f m (bound %.3f)\n",
        model == &r ? "priors" : "one wrong prior", summary.final_rms_px, mean.x(), mean.y(),
        mean.z(), rms, rms_bound);
    EXPECT_LT(summary.final_rms_px, 1.1 * kNoisePx * std::sqrt(2.0));
    EXPECT_LT(std::abs(mean.x()), 4.0 * sigma_h / std::sqrt(n));
    EXPECT_LT(std::abs(mean.y()), 4.0 * sigma_h / std::sqrt(n));
    EXPECT_LT(std::abs(mean.z()), 4.0 * sigma_v / std::sqrt(n));
    EXPECT_LT(rms, rms_bound);
  }
  // The image with the wrong prior stays with the others, 38 m from its prior.
  const Eigen::Vector3d centre = CameraCenterInWorld(with_wrong_prior.images[5].cam_from_world);
  EXPECT_LT((centre - CameraCenterInWorld(problem.truth.cam_from_world[5])).norm(), rms_bound);
  EXPECT_GT((centre - *with_wrong_prior.images[5].prior_center).norm(), 35.0);
}

// The angle (degrees) between the true up direction and the estimated one
// seen from each camera, averaged: the model's tilt.
double MeanVerticalErrorDeg(const Reconstruction& r, const std::vector<Rigid3d>& truth) {
  double sum = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const Eigen::Vector3d up = r.images[i].cam_from_world.rotation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d true_up = truth[i].rotation * Eigen::Vector3d::UnitZ();
    sum += std::acos(std::clamp(up.dot(true_up), -1.0, 1.0)) * 180.0 / kPi;
  }
  return sum / static_cast<double>(truth.size());
}

// Priors on 20 cameras along a straight street (3 m apart, 5 cm of jitter)
// that look 45 degrees east of north, the model tilted by 5 degrees about the
// street at the start: the priors barely see that roll (it moves the centres
// by 5 cm x 5 degrees), so without the upright prior it stays. With it the
// cameras' x axes (one heading) go back to horizontal, which fixes the roll
// about the street up to the street's slope, which the priors fix to
// sigma_v / sqrt(sum (x - mean x)^2) (1 sigma, x along the street): a slope
// error e turns into a roll of e cot(45 degrees), a tilt of e / sin(45
// degrees) in all, of which 4 sigma are allowed. The centres meet the bound
// of the priors test above.
TEST(BundleAdjustmentTest, UprightPriorHoldsTheRollAboutCollinearPriors) {
  Random random = testing::TestRandom();
  testing::SyntheticSceneOptions scene_options = StreetOptions(20);
  scene_options.camera_spacing_m = 3.0;
  scene_options.pixel_noise_sigma_px = 0.0;
  testing::SyntheticScene scene = testing::MakeSyntheticScene(scene_options);
  const double yaw = 45.0 * kPi / 180.0;
  for (size_t i = 0; i < scene.cam_from_world.size(); ++i) Turn(i, yaw, 0.0, &scene);
  Reproject(scene.camera, &random, &scene);
  Problem problem = MakeProblem(scene);
  Reconstruction& r = problem.reconstruction;
  const double sigma_h = 0.3, sigma_v = 0.3;
  const int n = static_cast<int>(r.images.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    ReconstructionImage& image = r.images[static_cast<size_t>(i)];
    const Eigen::Vector3d centre = CameraCenterInWorld(image.cam_from_world);
    centroid += centre / n;
    image.prior_center =
        centre + Eigen::Vector3d(random.Normal(0, sigma_h), random.Normal(0, sigma_h),
                                 random.Normal(0, sigma_v));
    image.prior_sigma_horizontal_m = sigma_h;
    image.prior_sigma_vertical_m = sigma_v;
  }
  Perturb(AllImages(r), true, &random, &r);
  const double tilt_rad = 5.0 * kPi / 180.0;
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitX()));
  const Sim3d tilted{1.0, tilt, centroid - tilt * centroid};
  for (ReconstructionImage& image : r.images) {
    image.cam_from_world = tilted.TransformPose(image.cam_from_world);
  }
  for (auto& [id, point] : r.points) point.position = tilted * point.position;
  const double start_tilt_deg = MeanVerticalErrorDeg(r, scene.cam_from_world);
  Reconstruction free = r;

  BundleAdjustmentOptions options;
  options.use_priors = true;
  const BundleAdjustmentSummary summary = BundleAdjust(&r, {}, options);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_EQ(summary.upright_residuals, n);
  EXPECT_FALSE(summary.rotation_held);  // the upright prior holds the roll
  options.upright_sigma_deg = 0.0;
  const BundleAdjustmentSummary free_summary = BundleAdjust(&free, {}, options);
  ASSERT_TRUE(free_summary.success) << free_summary.message;
  EXPECT_EQ(free_summary.upright_residuals, 0);

  double along2 = 0.0;  // sum (x - mean x)^2
  for (const Rigid3d& pose : scene.cam_from_world) {
    along2 += std::pow(CameraCenterInWorld(pose).x() - centroid.x(), 2);
  }
  const double tolerance_deg = 4.0 * sigma_v / std::sqrt(along2) / std::sin(yaw) * 180.0 / kPi;
  const double upright_tilt_deg = MeanVerticalErrorDeg(r, scene.cam_from_world);
  const double free_tilt_deg = MeanVerticalErrorDeg(free, scene.cam_from_world);
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    sum2 += (CameraCenterInWorld(r.images[static_cast<size_t>(i)].cam_from_world) -
             CameraCenterInWorld(scene.cam_from_world[static_cast<size_t>(i)]))
                .squaredNorm();
  }
  const double rms = std::sqrt(sum2 / n);
  const double s = std::sqrt((2.0 * sigma_h * sigma_h + sigma_v * sigma_v) / 3.0);
  std::printf(
      "tilt %.2f deg at the start: %.2f deg without the upright prior, %.4f deg with it "
      "(tolerance %.2f); RMS %.4f px; centre RMS %.3f m (bound %.3f)\n",
      start_tilt_deg, free_tilt_deg, upright_tilt_deg, tolerance_deg, summary.final_rms_px, rms,
      2.0 * s * std::sqrt(7.0 / n));
  EXPECT_GT(free_tilt_deg, 4.0);
  EXPECT_LT(upright_tilt_deg, tolerance_deg);
  EXPECT_LT(summary.final_rms_px, 1.1 * kNoisePx * std::sqrt(2.0));
  EXPECT_LT(rms, 2.0 * s * std::sqrt(7.0 / n));
}

TEST(BundleAdjustmentTest, IsDeterministic) {
  Random random = testing::TestRandom();
  Problem problem = MakeProblem(testing::MakeSyntheticScene(StreetOptions(8, 0.05)));
  Reconstruction& r = problem.reconstruction;
  r.refine_camera = true;
  Perturb(AllImages(r), true, &random, &r);
  Reconstruction again = r;
  const BundleAdjustmentSummary first = BundleAdjust(&r, {}, BundleAdjustmentOptions());
  const BundleAdjustmentSummary second = BundleAdjust(&again, {}, BundleAdjustmentOptions());
  ASSERT_TRUE(first.success) << first.message;
  EXPECT_EQ(first.iterations, second.iterations);
  EXPECT_EQ(first.final_rms_px, second.final_rms_px);
  for (size_t i = 0; i < r.images.size(); ++i) {
    ExpectSamePose(r.images[i].cam_from_world, again.images[i].cam_from_world);
  }
  for (const auto& [id, point] : r.points) {
    EXPECT_TRUE(point.position == again.points.at(id).position);
    EXPECT_EQ(point.mean_error_px, again.points.at(id).mean_error_px);
  }
  EXPECT_EQ(r.camera.fx, again.camera.fx);
  EXPECT_EQ(r.camera.distortion, again.camera.distortion);
}

TEST(BundleAdjustmentTest, CheckRejectsBadOptions) {
  using testing::ExpectCheckFails;
  using Options = BundleAdjustmentOptions;
  EXPECT_NO_THROW(Options().Check());
  ExpectCheckFails<Options>([](Options& o) { o.loss = static_cast<RobustLoss>(7); }, "loss");
  ExpectCheckFails<Options>([](Options& o) { o.loss_scale_px = 0.0; }, "loss_scale_px");
  ExpectCheckFails<Options>([](Options& o) { o.loss_scale_px = NAN; }, "loss_scale_px");
  ExpectCheckFails<Options>([](Options& o) { o.prior_loss_sigmas = -1.0; }, "prior_loss_sigmas");
  ExpectCheckFails<Options>([](Options& o) { o.upright_sigma_deg = -1.0; }, "upright_sigma_deg");
  ExpectCheckFails<Options>([](Options& o) { o.upright_sigma_deg = 90.0; }, "upright_sigma_deg");
  ExpectCheckFails<Options>([](Options& o) { o.max_iterations = 0; }, "max_iterations");
  ExpectCheckFails<Options>([](Options& o) { o.function_tolerance = -1e-6; }, "function_tolerance");
  ExpectCheckFails<Options>([](Options& o) { o.num_threads = 0; }, "num_threads");

  Problem problem = MakeProblem(testing::MakeSyntheticScene(StreetOptions(3)));
  Options bad;
  bad.max_iterations = 0;
  EXPECT_THROW(BundleAdjust(&problem.reconstruction, {}, bad), ConfigError);
  EXPECT_THROW(BundleAdjust(&problem.reconstruction, {5}, Options()), std::invalid_argument);
  problem.reconstruction.images[1].registered = false;
  EXPECT_THROW(BundleAdjust(&problem.reconstruction, {1}, Options()), std::invalid_argument);
}

}  // namespace
}  // namespace bimodal
