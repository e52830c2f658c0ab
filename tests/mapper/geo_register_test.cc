// Geo-registration on the synthetic street (world = ENU), moved into an
// arbitrary frame by a random similarity, with geotags made from the true
// centres plus Gaussian noise: sigma per horizontal axis, 1.5 sigma vertical.
//
// Tolerances come from the least-squares similarity (7 parameters) fitted to
// n centres with noise of mean per-axis variance s^2 = (2 sigma^2 + (1.5
// sigma)^2) / 3: the fitted centres' 3D error has mean square 7 s^2 / n, and
// the rotation error about an axis has standard deviation s / sqrt(I), I the
// centres' second moment about that axis, taken with the vertical sigma (the
// worst axis) to stay on the safe side. The tests allow 2x the RMS (a
// chi-square with 7 degrees of freedom beyond 4x its mean: p ~ 2e-4) and 4
// standard deviations of rotation.
#include "mapper/geo_register.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "shared/util/error.h"
#include "tests/helpers/random.h"
#include "tests/helpers/synthetic_scene.h"
#include "tools/sim/pose_problems.h"

namespace bimodal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kVerticalFactor = 1.5;
const Geodetic kOrigin{43.4723, -80.5449, 330.0};

double Degrees(double radians) { return radians * 180.0 / kPi; }

// The synthetic street with `n` cameras `spacing` apart; `bend` turns the
// second half of the track north (an L), so the centres span a plane.
testing::SyntheticScene Street(int n, double spacing, bool bend, uint64_t seed) {
  testing::SyntheticSceneOptions options;
  options.num_cameras = n;
  options.num_points = 100;
  options.camera_spacing_m = spacing;
  options.seed = seed;
  testing::SyntheticScene scene = testing::MakeSyntheticScene(options);
  if (!bend) return scene;
  const int half = n / 2;
  for (int i = half; i < n; ++i) {
    Rigid3d& pose = scene.cam_from_world[static_cast<size_t>(i)];
    const Eigen::Vector3d centre((half - 1) * spacing, (i - half + 1) * spacing,
                                 1.6 + 0.1 * (i - half));
    pose.translation = -(pose.rotation * centre);
  }
  return scene;
}

// Every centre exactly on the line y = 0, z = 1.6.
void MakeCollinear(testing::SyntheticScene* scene, double spacing) {
  for (size_t i = 0; i < scene->cam_from_world.size(); ++i) {
    Rigid3d& pose = scene->cam_from_world[i];
    pose.translation = -(pose.rotation * Eigen::Vector3d(static_cast<double>(i) * spacing, 0, 1.6));
  }
}

// A walk out east along y = -5 for 40 m, a U-turn (a half circle of radius
// 5 m) and back west along y = +5, one camera every 2 m looking 45 degrees
// left of the way (as the simulator's video does), pitched 5 degrees up and
// rolled by Gaussian noise of `roll_sigma_rad`: the x axes span a plane only
// through the turn.
testing::SyntheticScene UTurn(double roll_sigma_rad, Random* random) {
  testing::SyntheticScene scene;
  scene.camera = testing::DefaultSyntheticCamera();
  std::vector<std::pair<Eigen::Vector3d, double>> path;  // centre, heading (rad from east)
  for (double x = -20.0; x < 20.0; x += 2.0) path.push_back({{x, -5.0, 1.6}, 0.0});
  for (int k = 0; k < 8; ++k) {
    const double angle = -kPi / 2.0 + kPi * (k + 0.5) / 8.0;
    path.push_back({{20.0 + 5.0 * std::cos(angle), 5.0 * std::sin(angle), 1.6}, angle + kPi / 2.0});
  }
  for (double x = 20.0; x > -20.0; x -= 2.0) path.push_back({{x, 5.0, 1.6}, kPi});
  for (const auto& [centre, heading] : path) {
    const double yaw = heading + kPi / 4.0;
    const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0.0);
    Eigen::Matrix3d world_from_cam;  // right, down, forward of an upright camera
    world_from_cam.col(0) = forward.cross(Eigen::Vector3d::UnitZ());
    world_from_cam.col(1) = forward.cross(world_from_cam.col(0));
    world_from_cam.col(2) = forward;
    const Eigen::Quaterniond tilt =
        Eigen::AngleAxisd(random->Normal(0.0, roll_sigma_rad), Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(0.087, Eigen::Vector3d::UnitX());  // roll, then pitch up (camera frame)
    const Eigen::Quaterniond rotation(world_from_cam * tilt.toRotationMatrix());
    scene.cam_from_world.emplace_back(rotation.inverse(), -(rotation.inverse() * centre));
  }
  for (int j = 0; j < 50; ++j) {
    scene.points_in_world.emplace_back(random->Uniform(-30, 30), random->Uniform(-15, 15),
                                       random->Uniform(0, 10));
  }
  return scene;
}

// The angle (degrees) between the true and the estimated up direction seen
// from each camera, averaged: the map's tilt (yaw errors do not count).
double MeanVerticalErrorDeg(const Reconstruction& reconstruction,
                            const testing::SyntheticScene& truth) {
  double sum = 0.0;
  for (size_t i = 0; i < truth.cam_from_world.size(); ++i) {
    const Eigen::Vector3d up =
        reconstruction.images[i].cam_from_world.rotation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d true_up = truth.cam_from_world[i].rotation * Eigen::Vector3d::UnitZ();
    sum += Degrees(std::acos(std::clamp(up.dot(true_up), -1.0, 1.0)));
  }
  return sum / static_cast<double>(truth.cam_from_world.size());
}

Sim3d RandomSim3(Random* random) {
  return {random->Uniform(0.1, 10.0), RandomRotation(random),
          Eigen::Vector3d(random->Uniform(-500, 500), random->Uniform(-500, 500),
                          random->Uniform(-500, 500))};
}

// The scene in the frame `world_from_enu` maps ENU to; every image registered.
Reconstruction MakeReconstruction(const testing::SyntheticScene& scene,
                                  const Sim3d& world_from_enu) {
  Reconstruction reconstruction;
  reconstruction.camera = scene.camera;
  for (size_t i = 0; i < scene.cam_from_world.size(); ++i) {
    ReconstructionImage image;
    image.frame = static_cast<int>(i);
    image.name = "frame-" + std::to_string(i);
    image.registered = true;
    image.cam_from_world = world_from_enu.TransformPose(scene.cam_from_world[i]);
    reconstruction.images.push_back(image);
  }
  for (const Eigen::Vector3d& point : scene.points_in_world) {
    reconstruction.points[reconstruction.next_point_id++].position = world_from_enu * point;
  }
  return reconstruction;
}

std::vector<std::optional<Geotag>> MakeGeotags(const testing::SyntheticScene& scene, double sigma,
                                               Random* random) {
  const EnuFrame frame(kOrigin);
  std::vector<std::optional<Geotag>> geotags;
  for (const Rigid3d& pose : scene.cam_from_world) {
    const Eigen::Vector3d noise(random->Normal(0, sigma), random->Normal(0, sigma),
                                random->Normal(0, kVerticalFactor * sigma));
    geotags.emplace_back(Geotag{frame.ToGeodetic(CameraCenterInWorld(pose) + noise), sigma, false});
  }
  return geotags;
}

GeoRegisterOptions Options() {
  GeoRegisterOptions options;
  options.origin = kOrigin;
  options.vertical_factor = kVerticalFactor;
  return options;
}

// Mean per-axis noise of the geotags.
double MeanSigma(double sigma) {
  return sigma * std::sqrt((2.0 + kVerticalFactor * kVerticalFactor) / 3.0);
}

// 4 standard deviations of the rotation error about the axis with second
// moment `moment` (m^2), in degrees.
double RotationToleranceDeg(double sigma, double moment) {
  return Degrees(4.0 * kVerticalFactor * sigma / std::sqrt(moment));
}

// The farthest point from the centroid of the camera centres (m).
double PointReach(const testing::SyntheticScene& scene) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Rigid3d& pose : scene.cam_from_world) mean += CameraCenterInWorld(pose);
  mean /= static_cast<double>(scene.cam_from_world.size());
  double reach = 0.0;
  for (const Eigen::Vector3d& point : scene.points_in_world) {
    reach = std::max(reach, (point - mean).norm());
  }
  return reach;
}

// The centres' second moments about their centroid's principal axes
// (eigenvalues of sum(|r|^2 I - r r^T), increasing).
Eigen::Vector3d Moments(const testing::SyntheticScene& scene) {
  std::vector<Eigen::Vector3d> centres;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Rigid3d& pose : scene.cam_from_world) {
    centres.push_back(CameraCenterInWorld(pose));
    mean += centres.back();
  }
  mean /= static_cast<double>(centres.size());
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& c : centres) {
    const Eigen::Vector3d r = c - mean;
    inertia += r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
}

struct Errors {
  double centre_rms_m = 0.0;
  double centre_max_m = 0.0;
  double rotation_max_deg = 0.0;
  double point_max_m = 0.0;
};

Errors Compare(const Reconstruction& reconstruction, const testing::SyntheticScene& truth) {
  Errors errors;
  for (size_t i = 0; i < truth.cam_from_world.size(); ++i) {
    const Rigid3d& pose = reconstruction.images[i].cam_from_world;
    const double e =
        (CameraCenterInWorld(pose) - CameraCenterInWorld(truth.cam_from_world[i])).norm();
    errors.centre_rms_m += e * e;
    errors.centre_max_m = std::max(errors.centre_max_m, e);
    errors.rotation_max_deg =
        std::max(errors.rotation_max_deg,
                 Degrees(pose.rotation.angularDistance(truth.cam_from_world[i].rotation)));
  }
  errors.centre_rms_m =
      std::sqrt(errors.centre_rms_m / static_cast<double>(truth.cam_from_world.size()));
  for (const auto& [id, point] : reconstruction.points) {
    errors.point_max_m =
        std::max(errors.point_max_m,
                 (point.position - truth.points_in_world[static_cast<size_t>(id)]).norm());
  }
  return errors;
}

// Exact (bit-for-bit) equality of what GeoRegister may change.
void ExpectIdentical(const Reconstruction& a, const Reconstruction& b) {
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t i = 0; i < a.images.size(); ++i) {
    EXPECT_TRUE(a.images[i].cam_from_world.rotation.coeffs() ==
                b.images[i].cam_from_world.rotation.coeffs());
    EXPECT_TRUE(a.images[i].cam_from_world.translation == b.images[i].cam_from_world.translation);
    EXPECT_EQ(a.images[i].prior_center.has_value(), b.images[i].prior_center.has_value());
    EXPECT_EQ(a.images[i].prior_sigma_horizontal_m, b.images[i].prior_sigma_horizontal_m);
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (const auto& [id, point] : a.points) {
    EXPECT_TRUE(point.position == b.points.at(id).position);
  }
}

// An L-shaped track (20 cameras, 10 m apart: 90 m by 100 m) with 2 m geotag
// noise: poses and points come back to ENU truth, no up prior needed.
TEST(GeoRegisterTest, RecoversEnuPosesAndPointsFromNoisyGeotags) {
  Random random = testing::TestRandom();
  const int n = 20;
  const double sigma = 2.0;
  const testing::SyntheticScene truth = Street(n, 10.0, true, testing::TestSeed(1));
  Reconstruction reconstruction = MakeReconstruction(truth, RandomSim3(&random));
  const auto geotags = MakeGeotags(truth, sigma, &random);
  Reconstruction again = reconstruction;

  const GeoRegisterResult result = GeoRegister(&reconstruction, geotags, Options());
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(result.geotags, n);
  EXPECT_EQ(result.inliers, n);
  // One heading (the x axes parallel: no levelling) and no straight track.
  EXPECT_FALSE(result.up_prior_applied());
  EXPECT_EQ(result.up_prior_method, UpPriorMethod::kNone);
  ASSERT_EQ(result.residuals_m.size(), static_cast<size_t>(n));

  const double s = MeanSigma(sigma);
  const double centre_tolerance = 2.0 * s * std::sqrt(7.0 / n);
  const double rotation_tolerance_deg = RotationToleranceDeg(sigma, Moments(truth)(0));
  // A point r from the centroid moves by the centroid's error plus r times
  // the rotation and scale errors (the scale's is the smaller).
  const double point_tolerance =
      centre_tolerance + 2.0 * PointReach(truth) * rotation_tolerance_deg * kPi / 180.0;
  const Errors errors = Compare(reconstruction, truth);
  std::printf(
      "centres rms %.3f m max %.3f m (tolerance rms %.3f), rotation %.3f deg (%.3f), "
      "points max %.3f m (%.3f), geotag rms %.3f m\n",
      errors.centre_rms_m, errors.centre_max_m, centre_tolerance, errors.rotation_max_deg,
      rotation_tolerance_deg, errors.point_max_m, point_tolerance, result.rms_error_m);
  EXPECT_LT(errors.centre_rms_m, centre_tolerance);
  EXPECT_LT(errors.rotation_max_deg, rotation_tolerance_deg);
  EXPECT_LT(errors.point_max_m, point_tolerance);
  // The geotags' own scatter about the fit: ~ s sqrt(3 (n - 7/3) / n).
  EXPECT_NEAR(result.rms_error_m, s * std::sqrt(3.0), 0.5 * s * std::sqrt(3.0));

  // Poses and points moved by the same similarity: every projection stays.
  for (const testing::SyntheticObservation& o : truth.observations) {
    const auto pixel = [&](const Reconstruction& r) {
      return r.camera.Project(r.images[static_cast<size_t>(o.camera_index)].cam_from_world *
                              r.points.at(o.point_index).position);
    };
    EXPECT_LT((pixel(reconstruction) - pixel(again)).norm(), 1e-6);
  }

  // Deterministic: the same inputs give the same similarity, bit for bit.
  const GeoRegisterResult repeat = GeoRegister(&again, geotags, Options());
  EXPECT_TRUE(repeat.enu_from_world.rotation.coeffs() == result.enu_from_world.rotation.coeffs());
  EXPECT_TRUE(repeat.enu_from_world.translation == result.enu_from_world.translation);
  EXPECT_EQ(repeat.enu_from_world.scale, result.enu_from_world.scale);
}

// The simulator's U-turn (48 cameras on 40 m by 10 m) with 3 m horizontal and
// 4.5 m vertical geotag noise: the similarity alone tilts the map by
// 4.5 / sqrt(I) ~ 8 degrees (1 sigma; I ~ 1200 m^2 the centres' moment about
// the track's axis), several degrees on some of five draws. Levelled from the
// cameras (true roll 0.5 degrees rms) the vertical errs by at most 4 sigma_r
// / sqrt(lambda) (lambda the second eigenvalue of sum x x^T of the true x
// axes: the least-squares vertical's worst standard error is sigma_r /
// sqrt(lambda)), and the heading by 4 sigma / sqrt(the centres' horizontal
// moment) (the 2D similarity refitted to the geotags).
TEST(GeoRegisterTest, LevelsATurningTrackFromTheCameras) {
  Random random = testing::TestRandom();
  const double sigma = 3.0;
  const double roll_sigma = 0.5 * kPi / 180.0;
  const testing::SyntheticScene truth = UTurn(roll_sigma, &random);
  const int n = static_cast<int>(truth.cam_from_world.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Rigid3d& pose : truth.cam_from_world) {
    const Eigen::Vector3d x = pose.rotation.inverse() * Eigen::Vector3d::UnitX();
    scatter += x * x.transpose();
  }
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues()(1);
  const double vertical_tolerance_deg = Degrees(4.0 * roll_sigma / std::sqrt(lambda));
  const double heading_tolerance_deg = Degrees(4.0 * sigma / std::sqrt(Moments(truth)(2)));
  GeoRegisterOptions options = Options();
  options.max_error_m = 20.0;  // 3D noise of 3, 3 and 4.5 m stays inside
  double worst_similarity_tilt_deg = 0.0;
  for (int draw = 0; draw < 5; ++draw) {
    const Reconstruction start = MakeReconstruction(truth, RandomSim3(&random));
    const auto geotags = MakeGeotags(truth, sigma, &random);
    GeoRegisterOptions similarity_only = options;
    similarity_only.level_from_cameras = false;
    Reconstruction tilted = start;
    const GeoRegisterResult tilted_result = GeoRegister(&tilted, geotags, similarity_only);
    ASSERT_TRUE(tilted_result.success) << tilted_result.reason;
    EXPECT_EQ(tilted_result.up_prior_method, UpPriorMethod::kNone);  // not a straight track
    Reconstruction levelled = start;
    const GeoRegisterResult result = GeoRegister(&levelled, geotags, options);
    ASSERT_TRUE(result.success) << result.reason;
    EXPECT_EQ(result.up_prior_method, UpPriorMethod::kLevelFromCameras);
    EXPECT_TRUE(result.up_prior_applied());
    EXPECT_EQ(result.inliers, n);

    const double tilt_before = MeanVerticalErrorDeg(tilted, truth);
    const double tilt_after = MeanVerticalErrorDeg(levelled, truth);
    const Errors errors = Compare(levelled, truth);
    std::printf(
        "draw %d: tilt %.2f deg by the similarity, %.3f deg levelled (tolerance %.3f), "
        "correction %.2f deg; rotation %.2f deg (%.2f); centres rms %.2f m; geotag rms %.2f vs "
        "%.2f m\n",
        draw, tilt_before, tilt_after, vertical_tolerance_deg, result.tilt_correction_deg,
        errors.rotation_max_deg, vertical_tolerance_deg + heading_tolerance_deg,
        errors.centre_rms_m, result.rms_error_m, tilted_result.rms_error_m);
    worst_similarity_tilt_deg = std::max(worst_similarity_tilt_deg, tilt_before);
    EXPECT_LT(tilt_after, vertical_tolerance_deg);
    EXPECT_NEAR(result.tilt_correction_deg, tilt_before, tilt_after + 1e-6);
    EXPECT_LT(errors.rotation_max_deg, vertical_tolerance_deg + heading_tolerance_deg);
    EXPECT_LT(errors.centre_rms_m, 2.0 * MeanSigma(sigma) * std::sqrt(7.0 / n));
    // Fewer degrees of freedom fitted: the geotags' scatter grows, but little.
    EXPECT_GE(result.rms_error_m, tilted_result.rms_error_m - 1e-9);
    EXPECT_LT(result.rms_error_m, 1.2 * tilted_result.rms_error_m);
  }
  EXPECT_GT(worst_similarity_tilt_deg, 4.0);

  // Cameras rolled every which way (15 degrees rms) are not upright: the
  // similarity's own tilt stays.
  const testing::SyntheticScene rolled = UTurn(15.0 * kPi / 180.0, &random);
  Reconstruction reconstruction = MakeReconstruction(rolled, RandomSim3(&random));
  const GeoRegisterResult result =
      GeoRegister(&reconstruction, MakeGeotags(rolled, sigma, &random), options);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(result.up_prior_method, UpPriorMethod::kNone);
  EXPECT_EQ(result.tilt_correction_deg, 0.0);
}

// A straight street (40 cameras 3 m apart, 5 cm of sideways jitter) with 3 m
// geotag noise: the centres leave the roll about the track unobservable.
// Without the prior the roll is whatever the noise makes it (over five noise
// draws it ends up far from the truth at least once) while the geotag fit is
// as good; with the prior every camera is within a few degrees of the truth.
TEST(GeoRegisterTest, UpPriorFixesTheRollOfAStraightTrack) {
  Random random = testing::TestRandom();
  const int n = 40;
  const double sigma = 3.0;
  const testing::SyntheticScene truth = Street(n, 3.0, false, testing::TestSeed(1));
  // Yaw and pitch of the track: s / sqrt(moment about a cross axis).
  const double tolerance_deg = RotationToleranceDeg(sigma, Moments(truth)(1));
  double worst_free_roll_deg = 0.0;
  for (int draw = 0; draw < 5; ++draw) {
    const Reconstruction start = MakeReconstruction(truth, RandomSim3(&random));
    const auto geotags = MakeGeotags(truth, sigma, &random);
    GeoRegisterOptions free_options = Options();
    free_options.up_prior = false;
    Reconstruction free = start;
    const GeoRegisterResult free_result = GeoRegister(&free, geotags, free_options);
    ASSERT_TRUE(free_result.success) << free_result.reason;
    EXPECT_FALSE(free_result.up_prior_applied());
    Reconstruction upright = start;
    const GeoRegisterResult result = GeoRegister(&upright, geotags, Options());
    ASSERT_TRUE(result.success) << result.reason;
    EXPECT_TRUE(result.up_prior_applied());
    // One heading: no levelling, the fallback.
    EXPECT_EQ(result.up_prior_method, UpPriorMethod::kRollAboutTrack);
    EXPECT_GT(result.tilt_correction_deg, 0.0);

    const Errors free_errors = Compare(free, truth);
    const Errors errors = Compare(upright, truth);
    std::printf(
        "draw %d: rotation error without prior %.2f deg, with %.3f deg (tolerance %.3f); "
        "geotag rms %.4f vs %.4f m\n",
        draw, free_errors.rotation_max_deg, errors.rotation_max_deg, tolerance_deg,
        free_result.rms_error_m, result.rms_error_m);
    worst_free_roll_deg = std::max(worst_free_roll_deg, free_errors.rotation_max_deg);
    EXPECT_LT(errors.rotation_max_deg, tolerance_deg);
    // The roll barely moves the centres (5 cm off the axis): the geotags
    // cannot tell the two apart.
    EXPECT_NEAR(result.rms_error_m, free_result.rms_error_m, 0.02 * free_result.rms_error_m);
  }
  EXPECT_GT(worst_free_roll_deg, 30.0);
}

// Exactly collinear centres, which Umeyama refuses: the line model gives
// scale and direction, the up prior the roll; without the prior, or with
// cameras that agree on no down direction, a reason.
TEST(GeoRegisterTest, ExactlyCollinearCentresNeedTheUpPrior) {
  Random random = testing::TestRandom();
  const int n = 40;
  const double sigma = 3.0;
  testing::SyntheticScene truth = Street(n, 3.0, false, testing::TestSeed(1));
  MakeCollinear(&truth, 3.0);
  Reconstruction reconstruction = MakeReconstruction(truth, RandomSim3(&random));
  auto geotags = MakeGeotags(truth, sigma, &random);
  geotags[4]->position.lat_deg += 0.001;  // ~110 m north: an outlier
  const Reconstruction start = reconstruction;
  GeoRegisterOptions options = Options();
  options.max_error_m = 20.0;  // 3D noise of 3, 3 and 4.5 m stays inside

  GeoRegisterOptions no_prior = options;
  no_prior.up_prior = false;
  const GeoRegisterResult refused = GeoRegister(&reconstruction, geotags, no_prior);
  EXPECT_FALSE(refused.success);
  EXPECT_THAT(refused.reason, ::testing::HasSubstr("collinear"));
  ExpectIdentical(reconstruction, start);

  const GeoRegisterResult result = GeoRegister(&reconstruction, geotags, options);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(result.up_prior_method, UpPriorMethod::kRollAboutTrack);
  EXPECT_EQ(result.inliers, n - 1);
  EXPECT_GT(result.residuals_m[4], 90.0);
  const Errors errors = Compare(reconstruction, truth);
  const double tolerance_deg = RotationToleranceDeg(sigma, Moments(truth)(1));
  const double centre_tolerance = 2.0 * MeanSigma(sigma) * std::sqrt(7.0 / (n - 1));
  std::printf("collinear: rotation %.3f deg (tolerance %.3f), centres rms %.3f m (%.3f)\n",
              errors.rotation_max_deg, tolerance_deg, errors.centre_rms_m, centre_tolerance);
  EXPECT_LT(errors.rotation_max_deg, tolerance_deg);
  EXPECT_LT(errors.centre_rms_m, centre_tolerance);

  // Cameras turned every which way agree on no "down": nothing fixes the roll.
  for (ReconstructionImage& image : reconstruction.images) {
    const Eigen::Vector3d centre = CameraCenterInWorld(image.cam_from_world);
    image.cam_from_world.rotation = RandomRotation(&random);
    image.cam_from_world.translation = -(image.cam_from_world.rotation * centre);
  }
  const Reconstruction tumbled = reconstruction;
  const GeoRegisterResult lost = GeoRegister(&reconstruction, geotags, options);
  EXPECT_FALSE(lost.success);
  EXPECT_THAT(lost.reason, ::testing::HasSubstr("mean down vector"));
  std::printf("reason: %s\n", lost.reason.c_str());
  ExpectIdentical(reconstruction, tumbled);
}

// 2 of 10 geotags 100 m off: rejected, and the result is the registration
// on the 8 good ones alone.
TEST(GeoRegisterTest, RejectsOutlierGeotags) {
  Random random = testing::TestRandom();
  const int n = 10;
  const double sigma = 1.0;
  const testing::SyntheticScene truth = Street(n, 8.0, true, testing::TestSeed(1));
  const Reconstruction start = MakeReconstruction(truth, RandomSim3(&random));
  auto geotags = MakeGeotags(truth, sigma, &random);
  const EnuFrame frame(kOrigin);
  auto shift = [&](size_t i, const Eigen::Vector3d& offset) {
    geotags[i]->position = frame.ToGeodetic(frame.ToEnu(geotags[i]->position) + offset);
  };
  shift(3, {100, 0, 0});
  shift(7, {0, -100, 0});

  Reconstruction reconstruction = start;
  const GeoRegisterResult result = GeoRegister(&reconstruction, geotags, Options());
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(result.geotags, n);
  EXPECT_EQ(result.inliers, n - 2);
  EXPECT_GT(result.residuals_m[3], 90.0);
  EXPECT_GT(result.residuals_m[7], 90.0);
  const Errors errors = Compare(reconstruction, truth);
  const double centre_tolerance = 2.0 * MeanSigma(sigma) * std::sqrt(7.0 / (n - 2));
  const double rotation_tolerance_deg = RotationToleranceDeg(sigma, Moments(truth)(0));
  std::printf("outliers: centres rms %.3f m (tolerance %.3f), rotation %.3f deg (%.3f)\n",
              errors.centre_rms_m, centre_tolerance, errors.rotation_max_deg,
              rotation_tolerance_deg);
  EXPECT_LT(errors.rotation_max_deg, rotation_tolerance_deg);
  EXPECT_LT(errors.centre_rms_m, centre_tolerance);

  auto good = geotags;
  good[3].reset();
  good[7].reset();
  Reconstruction clean = start;
  const GeoRegisterResult clean_result = GeoRegister(&clean, good, Options());
  ASSERT_TRUE(clean_result.success) << clean_result.reason;
  EXPECT_NEAR(result.enu_from_world.scale, clean_result.enu_from_world.scale, 1e-9);
  EXPECT_LT(result.enu_from_world.rotation.angularDistance(clean_result.enu_from_world.rotation),
            1e-9);
  EXPECT_LT((result.enu_from_world.translation - clean_result.enu_from_world.translation).norm(),
            1e-6);
  EXPECT_NEAR(result.rms_error_m, clean_result.rms_error_m, 1e-9);
}

// Too few registered images with geotags (a geotag on an unregistered image
// does not count), or no consensus: a reason with the figures and the
// reconstruction untouched.
TEST(GeoRegisterTest, FailsWithAReasonAndLeavesTheReconstructionUnchanged) {
  Random random = testing::TestRandom();
  const testing::SyntheticScene truth = Street(10, 5.0, true, testing::TestSeed(1));
  Reconstruction reconstruction = MakeReconstruction(truth, RandomSim3(&random));
  reconstruction.images[7].registered = false;
  const auto all = MakeGeotags(truth, 1.0, &random);
  std::vector<std::optional<Geotag>> geotags(all.size());
  geotags[0] = all[0];
  geotags[4] = all[4];
  geotags[7] = all[7];
  const Reconstruction start = reconstruction;

  const GeoRegisterResult result = GeoRegister(&reconstruction, geotags, Options());
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.geotags, 2);
  EXPECT_EQ(result.reason, "2 registered images have geotags; 3 needed");
  ExpectIdentical(reconstruction, start);

  // Geotags scattered over a kilometre: no similarity explains 6 of them.
  const EnuFrame frame(kOrigin);
  for (auto& geotag : geotags) {
    geotag = Geotag{frame.ToGeodetic({random.Uniform(-500, 500), random.Uniform(-500, 500), 0}),
                    1.0, false};
  }
  GeoRegisterOptions options = Options();
  options.min_geotags = 6;
  const GeoRegisterResult scattered = GeoRegister(&reconstruction, geotags, options);
  EXPECT_FALSE(scattered.success);
  EXPECT_EQ(scattered.geotags, 9);
  EXPECT_THAT(scattered.reason, ::testing::HasSubstr("no consensus"));
  std::printf("reason: %s\n", scattered.reason.c_str());
  ExpectIdentical(reconstruction, start);
}

// Priors: the geotag's ENU position, its accuracy (or the default when 0) and
// vertical_factor times that; none without a geotag; unregistered images keep
// their pose but get their prior. The default origin is the first geotag.
TEST(GeoRegisterTest, SetsPriorsWithTheirSigmas) {
  Random random = testing::TestRandom();
  const testing::SyntheticScene truth = Street(10, 5.0, true, testing::TestSeed(1));
  Reconstruction reconstruction = MakeReconstruction(truth, RandomSim3(&random));
  reconstruction.images[8].registered = false;
  auto geotags = MakeGeotags(truth, 1.0, &random);
  for (size_t i = 0; i < geotags.size(); i += 2) geotags[i]->accuracy_m = 0.0;
  geotags[0].reset();
  geotags[5].reset();
  const Rigid3d unregistered_pose = reconstruction.images[8].cam_from_world;

  GeoRegisterOptions options;
  options.default_accuracy_m = 7.0;
  options.vertical_factor = 2.0;
  const GeoRegisterResult result = GeoRegister(&reconstruction, geotags, options);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(result.geotags, 7);
  EXPECT_EQ(result.residuals_m.size(), 7u);
  EXPECT_EQ(result.origin.lat_deg, geotags[1]->position.lat_deg);
  EXPECT_EQ(result.origin.lon_deg, geotags[1]->position.lon_deg);
  EXPECT_EQ(result.origin.alt_m, geotags[1]->position.alt_m);
  const EnuFrame frame(result.origin);
  for (size_t i = 0; i < geotags.size(); ++i) {
    const ReconstructionImage& image = reconstruction.images[i];
    if (!geotags[i]) {
      EXPECT_FALSE(image.prior_center.has_value()) << i;
      continue;
    }
    ASSERT_TRUE(image.prior_center.has_value()) << i;
    EXPECT_LT((*image.prior_center - frame.ToEnu(geotags[i]->position)).norm(), 1e-9);
    const double horizontal = i % 2 == 0 ? 7.0 : 1.0;
    EXPECT_EQ(image.prior_sigma_horizontal_m, horizontal) << i;
    EXPECT_EQ(image.prior_sigma_vertical_m, 2.0 * horizontal) << i;
  }
  EXPECT_TRUE(reconstruction.images[8].cam_from_world.translation == unregistered_pose.translation);
}

TEST(GeoRegisterTest, CheckRejectsBadOptions) {
  EXPECT_NO_THROW(GeoRegisterOptions().Check());
  auto rejects = [](auto change) {
    GeoRegisterOptions options;
    change(&options);
    EXPECT_THROW(options.Check(), ConfigError);
  };
  rejects([](GeoRegisterOptions* o) { o->max_error_m = 0.0; });
  rejects([](GeoRegisterOptions* o) { o->max_error_m = std::nan(""); });
  rejects([](GeoRegisterOptions* o) { o->min_geotags = 2; });
  rejects([](GeoRegisterOptions* o) { o->level_min_spread = 0.0; });
  rejects([](GeoRegisterOptions* o) { o->level_min_spread = 0.6; });
  rejects([](GeoRegisterOptions* o) { o->level_max_roll_deg = 0.0; });
  rejects([](GeoRegisterOptions* o) { o->level_max_roll_deg = 90.0; });
  rejects([](GeoRegisterOptions* o) { o->straight_ratio = 0.0; });
  rejects([](GeoRegisterOptions* o) { o->straight_ratio = 1.5; });
  rejects([](GeoRegisterOptions* o) { o->default_accuracy_m = -1.0; });
  rejects([](GeoRegisterOptions* o) { o->vertical_factor = 0.0; });
  rejects([](GeoRegisterOptions* o) { o->origin = Geodetic{91.0, 0.0, 0.0}; });

  Reconstruction reconstruction;
  reconstruction.images.resize(3);
  GeoRegisterOptions bad;
  bad.min_geotags = 1;
  EXPECT_THROW(GeoRegister(&reconstruction, std::vector<std::optional<Geotag>>(3), bad),
               ConfigError);
  EXPECT_THROW(GeoRegister(&reconstruction, std::vector<std::optional<Geotag>>(2), {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace bimodal
