// The vision pipeline on a synthetic planar scene: a textured plane 5 m in
// front of the one key frame (its landmarks are the key frame's own SIFT
// features back-projected onto the plane), and shots rendered from other
// poses by the plane's homography. Real SIFT, real index, real P3P RANSAC;
// the truth is exact, so the tolerances come from pixel noise alone.
#include <array>
#include <cmath>
#include <iostream>
#include <optional>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "localizer/landmark_index.h"
#include "localizer/retrieval.h"
#include "localizer/vision.h"
#include "shared/features/grid_sift.h"
#include "shared/features/signature.h"
#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"
#include "tools/sim/synthetic_scene.h"

namespace bimodal {
namespace {

constexpr double kPlaneDepth = 5.0;  // metres, the plane z = 5 of the key frame

Camera TestCamera() { return DefaultSyntheticCamera(); }  // 640 x 480, f = 500 px

// Smoothed noise with blobs and boxes: corners and blobs at every scale.
cv::Mat Texture(uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(480, 640, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3.0);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  for (int i = 0; i < 150; ++i) {
    const cv::Point a(rng.uniform(0, 640), rng.uniform(0, 480));
    const int size = rng.uniform(4, 30);
    const cv::Scalar colour(rng.uniform(0, 255));
    if (i % 2 == 0) {
      cv::circle(noise, a, size, colour, cv::FILLED);
    } else {
      cv::rectangle(noise, a, a + cv::Point(size, size * 2 / 3), colour, cv::FILLED);
    }
  }
  cv::Mat bgr;
  cv::cvtColor(noise, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// A map of one key frame at the origin looking at the plane.
Map PlaneMap(const cv::Mat& image) {
  Map map;
  map.cameras.push_back({1, TestCamera()});
  const GridSiftOptions features_options;
  const Features features = ExtractGridSift(image, features_options);
  KeyFrame key;
  key.frame_id = 0;
  key.name = "key.png";
  key.camera_id = 1;
  key.keypoints = features.keypoints;
  key.descriptors = features.descriptors;
  key.signature = ComputeSignature(features, 16, SignatureOptions());
  const Camera camera = TestCamera();
  for (size_t i = 0; i < features.keypoints.size(); ++i) {
    const Eigen::Vector3d ray =
        camera.PixelToBearing({features.keypoints[i].x, features.keypoints[i].y});
    Landmark landmark;
    landmark.landmark_id = i;
    landmark.position_in_map = ray * (kPlaneDepth / ray.z());
    const auto row = features.descriptors.row(static_cast<Eigen::Index>(i));
    landmark.descriptor.assign(row.data(), row.data() + row.size());
    landmark.observations.push_back({0, static_cast<uint32_t>(i)});
    map.landmarks.push_back(landmark);
    key.landmark_ids.push_back(i);
  }
  map.key_frames.push_back(key);
  map.Check("PlaneMap");
  return map;
}

// The key frame's image of the plane seen from `cam_from_map`.
Shot RenderShot(const cv::Mat& image, const Rigid3d& cam_from_map) {
  const Camera camera = TestCamera();
  const Eigen::Matrix3d k = camera.CalibrationMatrix();
  const Eigen::Matrix3d r = cam_from_map.rotation.toRotationMatrix();
  // H = K (R + t n^T / d) K^-1 for the plane n^T X = d, n = z.
  const Eigen::Matrix3d h =
      k * (r + cam_from_map.translation * Eigen::Vector3d::UnitZ().transpose() / kPlaneDepth) *
      k.inverse();
  cv::Mat homography(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) homography.at<double>(i, j) = h(i, j);
  }
  Shot shot;
  shot.path = "shot.png";
  cv::warpPerspective(image, shot.image, homography, image.size(), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(128, 128, 128));
  shot.camera = camera;
  shot.intrinsics_source = "file";
  return shot;
}

Rigid3d ShotPose() {
  // 8 degrees of yaw and 3 of pitch, 0.6 m right and 0.4 m towards the plane.
  const Eigen::Quaterniond rotation(
      Eigen::AngleAxisd(8.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d center(0.6, -0.1, 0.4);
  return Rigid3d(rotation, -(rotation * center));
}

class VisionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    texture_ = Texture(7);
    map_ = PlaneMap(texture_);
  }
  cv::Mat texture_;
  Map map_;
};

TEST_F(VisionTest, PlacesAShotOfTheMappedPlane) {
  const VisionLocalizer localizer(map_, VisionOptions());
  const Rigid3d truth = ShotPose();
  const VisionResult result = localizer.Localize(RenderShot(texture_, truth));
  ASSERT_TRUE(result.accepted) << result.reason;
  ASSERT_FALSE(result.places.empty());
  std::cout << "[ measured ] plane shot: " << result.places.front().pose.num_inliers
            << " inliers, position error "
            << (result.position_in_map - CameraCenterInWorld(truth)).norm() * 1000.0
            << " mm, rotation error "
            << result.cam_from_map.rotation.angularDistance(truth.rotation) * 180.0 / M_PI
            << " deg, accuracy " << result.accuracy << " m\n";
  EXPECT_GE(result.places.front().pose.num_inliers, 100u);
  // At 5 m with f = 500 a pixel is 1 cm on the plane; over ~1000 inliers
  // with SIFT's sub-pixel noise on a resampled image the pose is good to a
  // fraction of a millimetre (0.12 mm measured): 2 mm and 0.05 degrees.
  EXPECT_LT((result.position_in_map - CameraCenterInWorld(truth)).norm(), 0.002);
  EXPECT_LT(result.cam_from_map.rotation.angularDistance(truth.rotation) * 180.0 / M_PI, 0.05);
  EXPECT_GT(result.accuracy, 0.0);
  EXPECT_EQ(result.retrieval.candidates.size(), 1u);
  EXPECT_DOUBLE_EQ(result.retrieval.candidates.front().probability, 1.0);
  // The inliers' distances (the paper's L_A, L_B, ...) are those to the plane.
  ASSERT_FALSE(result.landmark_distances.empty());
  EXPECT_GT(result.landmark_distances.front(), kPlaneDepth - 0.5);
  EXPECT_LT(result.landmark_distances.back(), 8.0);
  EXPECT_GT(result.timings.total, 0.0);
}

TEST_F(VisionTest, SameShotSameSeedSameResult) {
  const VisionLocalizer localizer(map_, VisionOptions());
  const Shot shot = RenderShot(texture_, ShotPose());
  const VisionResult a = localizer.Localize(shot);
  const VisionResult b = VisionLocalizer(map_, VisionOptions()).Localize(shot);
  ASSERT_TRUE(a.accepted && b.accepted);
  EXPECT_EQ(a.cam_from_map.translation, b.cam_from_map.translation);
  EXPECT_EQ(a.cam_from_map.rotation.coeffs(), b.cam_from_map.rotation.coeffs());
  EXPECT_EQ(a.places.front().pose.num_inliers, b.places.front().pose.num_inliers);
}

// `shot` as a lens of OpenCV coefficients `distortion` (on the shot's camera)
// would have taken it: each output pixel samples the pinhole image where its
// undistorted ray lands.
Shot Distorted(const Shot& shot, const std::vector<double>& distortion) {
  Camera lens = shot.camera;
  lens.distortion = distortion;
  cv::Mat map_x(shot.image.size(), CV_32FC1);
  cv::Mat map_y(shot.image.size(), CV_32FC1);
  for (int y = 0; y < shot.image.rows; ++y) {
    for (int x = 0; x < shot.image.cols; ++x) {
      const Eigen::Vector2d normalized = lens.PixelToNormalized({x, y});
      map_x.at<float>(y, x) = static_cast<float>(shot.camera.fx * normalized.x() + shot.camera.cx);
      map_y.at<float>(y, x) = static_cast<float>(shot.camera.fy * normalized.y() + shot.camera.cy);
    }
  }
  Shot out = shot;
  cv::remap(shot.image, out.image, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(128, 128, 128));
  return out;
}

// A shot through barrel distortion (k1 = -0.05, the simulator's lens) with
// a pinhole EXIF camera: k1 is refined with the pose and the focal length
// held; from a file the camera is taken as it is. Tolerances from this
// plane at 5 m (0.12 mm with an exact camera, above): k1 within 0.005, the
// refined centre within 2 mm as with an exact camera, and at least twice
// nearer than the pinhole's (measured below).
TEST_F(VisionTest, RefinesTheDistortionOfAShotWithoutCalibration) {
  const Rigid3d truth = ShotPose();
  Shot shot = Distorted(RenderShot(texture_, truth), {-0.05, 0.0, 0.0, 0.0});
  const auto error = [&](const VisionResult& result) {
    return (result.position_in_map - CameraCenterInWorld(truth)).norm();
  };
  const VisionResult from_file = VisionLocalizer(map_, VisionOptions()).Localize(shot);
  ASSERT_TRUE(from_file.accepted) << from_file.reason;
  EXPECT_FALSE(from_file.places.front().intrinsics.refined);

  shot.intrinsics_source = "exif";
  const VisionResult refined = VisionLocalizer(map_, VisionOptions()).Localize(shot);
  ASSERT_TRUE(refined.accepted) << refined.reason;
  const RefinedIntrinsics& intrinsics = refined.places.front().intrinsics;
  ASSERT_TRUE(intrinsics.refined);
  EXPECT_NEAR(intrinsics.camera.distortion[0], -0.05, 0.005);
  EXPECT_EQ(intrinsics.camera.fx, shot.camera.fx);
  EXPECT_EQ(intrinsics.focal_sigma, 0.0);
  std::cout << "[ measured ] distorted plane shot: k1 " << intrinsics.camera.distortion[0]
            << " (sigma " << intrinsics.k1_sigma << "), centre error " << error(refined) * 1000.0
            << " mm refined, " << error(from_file) * 1000.0 << " mm as a pinhole\n";
  EXPECT_LT(error(refined), 0.002);
  EXPECT_LT(2.0 * error(refined), error(from_file));
  const nlohmann::json json = VisionResultJson(map_, shot, refined, nullptr);
  EXPECT_TRUE(json["vision"]["intrinsics"]["refined"].get<bool>());
  EXPECT_NEAR(json["vision"]["intrinsics"]["distortion"][0].get<double>(), -0.05, 0.005);

  const auto expect_error = [](auto change, const char* field) {
    testing::ExpectCheckFails<VisionOptions>(change, field);
  };
  expect_error([](VisionOptions& o) { o.exif_focal_sigma = -0.01; }, "exif_focal_sigma");
  expect_error([](VisionOptions& o) { o.guessed_focal_sigma = 0.0; }, "guessed_focal_sigma");
  expect_error([](VisionOptions& o) { o.k1_sigma = std::nan(""); }, "k1_sigma");

  VisionOptions off;
  off.refine_intrinsics = false;
  const VisionResult as_given = VisionLocalizer(map_, off).Localize(shot);
  ASSERT_TRUE(as_given.accepted) << as_given.reason;
  EXPECT_FALSE(as_given.places.front().intrinsics.refined);
  EXPECT_EQ(as_given.position_in_map, from_file.position_in_map);
}

TEST_F(VisionTest, RejectsAShotOfAnotherPlace) {
  const VisionLocalizer localizer(map_, VisionOptions());
  const VisionResult result = localizer.Localize(RenderShot(Texture(99), ShotPose()));
  EXPECT_FALSE(result.accepted);
  EXPECT_FALSE(result.reason.empty());
}

TEST_F(VisionTest, RejectsABlankShot) {
  const VisionLocalizer localizer(map_, VisionOptions());
  Shot shot = RenderShot(texture_, ShotPose());
  shot.image.setTo(cv::Scalar(128, 128, 128));
  const VisionResult result = localizer.Localize(shot);
  EXPECT_FALSE(result.accepted);
  EXPECT_EQ(result.num_features, 0u);
}

TEST_F(VisionTest, SearchAreaWithoutKeyFramesRejects) {
  const VisionLocalizer localizer(map_, VisionOptions());
  const VisionResult result =
      localizer.Localize(RenderShot(texture_, ShotPose()), SearchArea{{100.0, 0.0}, 10.0});
  EXPECT_FALSE(result.accepted);
  EXPECT_NE(result.reason.find("search area"), std::string::npos) << result.reason;
  // An area holding the key frame changes nothing.
  EXPECT_TRUE(
      localizer.Localize(RenderShot(texture_, ShotPose()), SearchArea{{0.0, 0.0}, 10.0}).accepted);
}

// The registration error added to the pose's is the key frames' own where
// they have one, else the map's registration_rms.
TEST_F(VisionTest, RadiusHoldsTheRegistrationErrorOfTheKeyFramesSeeingTheShot) {
  ASSERT_EQ(map_.key_frames.size(), 1u);
  map_.build.parameters[kRegistrationRmsParameter] = "2";
  const Shot shot = RenderShot(texture_, ShotPose());
  const VisionResult global = VisionLocalizer(map_, VisionOptions()).Localize(shot);
  ASSERT_TRUE(global.accepted) << global.reason;
  EXPECT_DOUBLE_EQ(global.registration_variance, 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(global.places.front().registration_variance, 4.0 / 3.0);

  map_.key_frames[0].registration_error = 0.6;
  const VisionResult local = VisionLocalizer(map_, VisionOptions()).Localize(shot);
  ASSERT_TRUE(local.accepted) << local.reason;
  EXPECT_NEAR(local.registration_variance, 0.36 / 3.0, 1e-12);  // a mean of equal terms
  EXPECT_NEAR(local.places.front().registration_variance, 0.36 / 3.0, 1e-12);
  // The pose's own variance is a few mm^2 (see above); the registration's
  // 0.12 m^2 on each axis dominates: 95% radius sqrt(5.991 * 0.12) = 0.848 m.
  EXPECT_NEAR(local.accuracy, std::sqrt(5.991 * 0.12), 0.01);
  EXPECT_NEAR(global.accuracy, std::sqrt(5.991 * 4.0 / 3.0), 0.01);
  const nlohmann::json json = VisionResultJson(map_, shot, local, nullptr);
  EXPECT_NEAR(json["vision"]["places"][0]["registration_rms"].get<double>(), 0.6, 1e-12);
  // --map-registration-rms: the map's figure even where the key frame has its own.
  VisionOptions map_rms;
  map_rms.key_frame_registration_errors = false;
  const VisionResult old_style = VisionLocalizer(map_, map_rms).Localize(shot);
  ASSERT_TRUE(old_style.accepted) << old_style.reason;
  EXPECT_DOUBLE_EQ(old_style.registration_variance, 4.0 / 3.0);
}

// Three copies of the key frame (ids 10, 20, 30, not their indices): 10 with
// error 0.3 m sees every landmark, 20 with 0.9 m every other one, 30 with
// none sees them all. The variance is the mean over the inliers'
// observations by frames with an error, a third of it on each axis.
TEST_F(VisionTest, RegistrationVarianceWeighsTheKeyFramesByTheirObservations) {
  Map map = map_;
  map.build.parameters[kRegistrationRmsParameter] = "2";
  const KeyFrame original = map.key_frames.front();
  map.key_frames.clear();
  const std::array<std::pair<uint32_t, std::optional<double>>, 3> frames = {
      {{10, 0.3}, {20, 0.9}, {30, std::nullopt}}};
  for (const auto& [id, error] : frames) {
    KeyFrame frame = original;
    frame.frame_id = id;
    frame.name = "key-" + std::to_string(id) + ".png";
    frame.registration_error = error;
    map.key_frames.push_back(frame);
  }
  for (Landmark& landmark : map.landmarks) {
    const uint32_t keypoint = landmark.observations.front().keypoint_index;
    landmark.observations = {{10, keypoint}, {30, keypoint}};
    if (landmark.landmark_id % 2 == 0) landmark.observations.push_back({20, keypoint});
  }
  for (size_t i = 0; i < map.key_frames[1].landmark_ids.size(); ++i) {
    if (map.key_frames[1].landmark_ids[i] % 2 != 0) map.key_frames[1].landmark_ids[i] = kNoLandmark;
  }
  map.Check("three key frames");
  const VisionResult result =
      VisionLocalizer(map, VisionOptions()).Localize(RenderShot(texture_, ShotPose()));
  ASSERT_TRUE(result.accepted) << result.reason;
  const VisualPlace& place = result.places.front();
  double sum = 0.0;
  int count = 0;
  for (const size_t l : place.inlier_landmarks) {
    sum += 0.3 * 0.3;
    ++count;
    if (map.landmarks[l].landmark_id % 2 == 0) {
      sum += 0.9 * 0.9;
      ++count;
    }
  }
  ASSERT_GT(count, 100);
  EXPECT_NEAR(place.registration_variance, sum / count / 3.0, 1e-12);
  // Neither 0.3 m alone nor the mean over the two frames (0.45 m^2).
  EXPECT_GT(place.registration_variance, 0.09 / 3.0 + 0.01);
  EXPECT_LT(place.registration_variance, 0.45 / 3.0 - 0.01);
}

TEST_F(VisionTest, MapWithoutRecordedOptionsUsesTheDefaults) {
  EXPECT_EQ(FeatureOptionsOfMap(map_).grid_rows, 4);
  EXPECT_EQ(SignatureOptionsOfMap(map_).kind, SignatureKind::kWords);
  for (const char* grid : {"3by3", "4x4junk", "0x4", "x4"}) {
    map_.build.parameters["grid"] = grid;
    EXPECT_THROW(FeatureOptionsOfMap(map_, "street.map"), InputError) << grid;
  }
  map_.build.parameters["grid"] = "4x4";
  map_.build.parameters["root_sift"] = "yes";
  EXPECT_THROW(FeatureOptionsOfMap(map_), InputError);
  map_.build.parameters["root_sift"] = "true";
  map_.build.parameters[kRegistrationRmsParameter] = "0.5m";
  try {
    const VisionLocalizer localizer(map_, VisionOptions(), "street.map");
    ADD_FAILURE() << "a broken registration_rms was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("street.map"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("registration_rms"), std::string::npos);
  }
}

// The plane mapped twice, as two components sharing no landmark: key frame 0
// keeps the even landmarks, key frame 1 (a copy of it) the odd ones, and
// that component is moved by `offset` (how two components registered by
// their geotags lie apart), each key frame with a registration error of
// 0.5 m. The shot sees both: two places with about half the inliers each.
Map TwoComponentMap(const Map& plane, const Eigen::Vector3d& offset) {
  Map map = plane;
  KeyFrame second = map.key_frames.front();
  second.frame_id = 1;
  second.name = "key-b.png";
  second.cam_from_map.translation -= second.cam_from_map.rotation * offset;
  KeyFrame& first = map.key_frames.front();
  for (size_t i = 0; i < map.landmarks.size(); ++i) {
    Landmark& landmark = map.landmarks[i];
    if (i % 2 == 0) {
      second.landmark_ids[landmark.observations.front().keypoint_index] = kNoLandmark;
    } else {
      first.landmark_ids[landmark.observations.front().keypoint_index] = kNoLandmark;
      landmark.position_in_map += offset;
      landmark.observations.front().frame_id = 1;
    }
  }
  first.registration_error = 0.5;
  second.registration_error = 0.5;
  map.key_frames.push_back(second);
  map.Check("TwoComponentMap");
  return map;
}

// Two places that put the camera at one position within their registration
// errors are one spot, not rivals: the shot is accepted, with both places'
// probability on its side; moved 5 m apart (ten times the 0.5 m error), they
// are rivals and the shot is ambiguous. The inlier temperature is raised so
// that the two places, whose inlier counts differ by a few per cent, are
// about equally probable (their retrieval masses are equal).
TEST_F(VisionTest, PlacesThatAgreeInPositionAreNotRivals) {
  const Shot shot = RenderShot(texture_, ShotPose());
  const Eigen::Vector3d truth = CameraCenterInWorld(ShotPose());
  VisionOptions options;
  options.inlier_temperature = 1000.0;
  const Map near = TwoComponentMap(map_, Eigen::Vector3d(0.3, 0.0, 0.0));
  const VisionResult agree = VisionLocalizer(near, options).Localize(shot);
  ASSERT_EQ(agree.places.size(), 2u) << agree.reason;
  ASSERT_TRUE(agree.places[0].pose.success && agree.places[1].pose.success);
  std::cout << "[ measured ] two components 0.3 m apart: inliers "
            << agree.places[0].pose.num_inliers << " and " << agree.places[1].pose.num_inliers
            << ", probabilities " << agree.places[0].probability << " and "
            << agree.places[1].probability << "; " << agree.reason << "\n";
  EXPECT_GE(agree.places[1].probability, 0.5 * agree.places[0].probability);  // a rival before
  EXPECT_TRUE(agree.accepted) << agree.reason;
  EXPECT_TRUE(agree.places[0].agrees_with_best);
  EXPECT_TRUE(agree.places[1].agrees_with_best);
  EXPECT_LT((agree.position_in_map - truth).norm(), 0.3 + 0.01);  // one component's pose
  const nlohmann::json json = VisionResultJson(near, shot, agree, nullptr);
  EXPECT_TRUE(json["vision"]["places"][1]["agrees_with_best"].get<bool>());

  const Map far = TwoComponentMap(map_, Eigen::Vector3d(5.0, 0.0, 0.0));
  const VisionResult rivals = VisionLocalizer(far, options).Localize(shot);
  ASSERT_EQ(rivals.places.size(), 2u) << rivals.reason;
  EXPECT_FALSE(rivals.accepted);
  EXPECT_NE(rivals.reason.find("ambiguous"), std::string::npos) << rivals.reason;
  EXPECT_FALSE(rivals.places[1].agrees_with_best);

  // A gate of 0 makes every other place a rival, as before the gate.
  VisionOptions strict = options;
  strict.same_position_gate = 0.0;
  EXPECT_FALSE(VisionLocalizer(near, strict).Localize(shot).accepted);
  strict.same_position_gate = -1.0;
  EXPECT_THROW(VisionLocalizer(near, strict), ConfigError);
}

// Three landmarks: a, a near-twin of a (repeated structure), and b.
Map TwinMap() {
  Map map;
  map.cameras.push_back({1, TestCamera()});
  cv::RNG rng(3);
  std::vector<std::vector<uint8_t>> descriptors(3, std::vector<uint8_t>(128));
  for (int c = 0; c < 128; ++c) {
    descriptors[0][c] = static_cast<uint8_t>(rng.uniform(0, 200));
    descriptors[1][c] = static_cast<uint8_t>(descriptors[0][c] + (c % 16 == 0 ? 4 : 0));
    descriptors[2][c] = static_cast<uint8_t>(rng.uniform(0, 200));
  }
  for (uint64_t i = 0; i < 3; ++i) {
    Landmark landmark;
    landmark.landmark_id = i;
    landmark.descriptor = descriptors[i];
    map.landmarks.push_back(landmark);
  }
  return map;
}

// Landmark 0 is queried halfway to its twin (equally near both); the
// others exactly.
DescriptorMatrix Queries(const Map& map, const std::vector<size_t>& landmarks) {
  DescriptorMatrix queries(static_cast<Eigen::Index>(landmarks.size()), 128);
  for (size_t r = 0; r < landmarks.size(); ++r) {
    for (int c = 0; c < 128; ++c) {
      const int halfway = landmarks[r] == 0 && c % 16 == 0 ? 2 : 0;
      queries(static_cast<Eigen::Index>(r), c) =
          static_cast<uint8_t>(map.landmarks[landmarks[r]].descriptor[c] + halfway);
    }
  }
  return queries;
}

TEST(LandmarkIndexTest, RatioTestSubsetAndOneFeaturePerLandmark) {
  const Map map = TwinMap();
  const LandmarkIndex index(map, LandmarkIndexOptions());
  ASSERT_EQ(index.size(), 3u);
  // a is ambiguous with its twin; b is not.
  const std::vector<LandmarkMatch> all = index.Match(Queries(map, {0, 2}), 0.8, {});
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].feature, 1);
  EXPECT_EQ(all[0].landmark, 2u);
  // Without the twin among the allowed landmarks, a matches a.
  const std::vector<LandmarkMatch> subset = index.Match(Queries(map, {0}), 0.8, {1, 0, 1});
  ASSERT_EQ(subset.size(), 1u);
  EXPECT_EQ(subset[0].landmark, 0u);
  EXPECT_FLOAT_EQ(subset[0].distance, std::sqrt(32.0f));  // 8 dimensions 2 apart
  // Two features on b: one match.
  EXPECT_EQ(index.Match(Queries(map, {2, 2}), 0.8, {}).size(), 1u);
}

TEST(RetrievalTest, ProbabilitiesFavourTheNearestSignature) {
  Map map;
  map.cameras.push_back({1, TestCamera()});
  // Eight key frames 10 m apart; signatures of 16 bytes, frame k with k * 4
  // bits flipped against the shot's.
  const std::vector<uint8_t> shot(16, 0);
  for (uint32_t k = 0; k < 8; ++k) {
    KeyFrame key;
    key.frame_id = k;
    key.name = "k" + std::to_string(k);
    key.camera_id = 1;
    key.cam_from_map = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-10.0 * k, 0, 0));
    key.signature.assign(16, 0);
    for (uint32_t b = 0; b < 4 * k + 2; ++b) key.signature[b / 8] |= 1u << (b % 8);
    map.key_frames.push_back(key);
  }
  const RetrievalResult result = Retrieve(map, shot, RetrievalOptions());
  ASSERT_EQ(result.candidates.size(), 8u);
  double sum = 0.0;
  for (size_t i = 0; i < result.candidates.size(); ++i) {
    sum += result.candidates[i].probability;
    EXPECT_EQ(result.candidates[i].key_frame, i);  // nearest first
    if (i > 0) {
      EXPECT_LT(result.candidates[i].probability, result.candidates[i - 1].probability);
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  // A hotter softmax spreads the mass.
  RetrievalOptions hot;
  hot.temperature = 10.0;
  EXPECT_LT(Retrieve(map, shot, hot).candidates.front().probability,
            result.candidates.front().probability);
  // The search area keeps frames 2 and 3 (centres at x = 20 and 30).
  RetrievalOptions area;
  area.search_area = SearchArea{{25.0, 0.0}, 6.0};
  const RetrievalResult near = Retrieve(map, shot, area);
  ASSERT_EQ(near.candidates.size(), 2u);
  EXPECT_EQ(near.candidates[0].key_frame, 2u);
  // A signature of another layout matches nothing, with the reason.
  const RetrievalResult none = Retrieve(map, std::vector<uint8_t>(8, 0), RetrievalOptions());
  EXPECT_TRUE(none.candidates.empty());
  EXPECT_FALSE(none.reason.empty());
  RetrievalOptions bad;
  bad.temperature = 0.0;
  EXPECT_THROW(Retrieve(map, shot, bad), ConfigError);
}

}  // namespace
}  // namespace bimodal
