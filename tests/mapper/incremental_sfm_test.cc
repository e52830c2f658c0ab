// Incremental SfM on synthetic streets with known geometry: the
// correspondences come from the scene's own projections (0.5 px noise, some
// wrong matches), so the test checks reconstruction, not feature matching.
#include "mapper/incremental_sfm.h"

#include <cmath>
#include <iostream>
#include <map>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "shared/geometry/sim3.h"
#include "shared/util/error.h"
#include "shared/util/random.h"
#include "tests/helpers/synthetic_scene.h"

namespace bimodal {
namespace {

// The scene as reconstruction images (one keypoint per observation) and
// the matches between cameras up to `reach` apart. `wrong_ratio` of the
// matches of each pair are replaced by random pairings of keypoints.
struct Problem {
  Reconstruction images;
  std::vector<ImagePair> pairs;
  testing::SyntheticScene scene;
  // keypoint -> scene point, per image
  std::vector<std::vector<int>> point_of_keypoint;
};

Problem MakeProblem(const testing::SyntheticSceneOptions& scene_options, int reach,
                    double wrong_ratio, int first_camera = 0) {
  Problem problem;
  problem.scene = testing::MakeSyntheticScene(scene_options);
  const size_t n = problem.scene.cam_from_world.size();
  problem.images.camera = problem.scene.camera;
  problem.images.images.resize(n);
  problem.point_of_keypoint.resize(n);
  std::vector<std::map<int, int>> keypoint_of_point(n);
  for (const testing::SyntheticObservation& o : problem.scene.observations) {
    ReconstructionImage& image = problem.images.images[static_cast<size_t>(o.camera_index)];
    keypoint_of_point[static_cast<size_t>(o.camera_index)][o.point_index] =
        static_cast<int>(image.features.keypoints.size());
    problem.point_of_keypoint[static_cast<size_t>(o.camera_index)].push_back(o.point_index);
    Keypoint keypoint;
    keypoint.x = static_cast<float>(o.pixel.x());
    keypoint.y = static_cast<float>(o.pixel.y());
    image.features.keypoints.push_back(keypoint);
  }
  for (size_t i = 0; i < n; ++i) {
    ReconstructionImage& image = problem.images.images[i];
    image.frame = first_camera + static_cast<int>(i);
    image.name = "frame-" + std::to_string(image.frame);
    image.features.width = problem.scene.camera.width;
    image.features.height = problem.scene.camera.height;
    image.point_of_keypoint.assign(image.features.keypoints.size(), kNoPoint);
  }
  Random random(scene_options.seed + 100);
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = a + 1; b < n && b <= a + static_cast<size_t>(reach); ++b) {
      ImagePair pair{static_cast<int>(a), static_cast<int>(b), {}};
      for (const auto& [point, keypoint] : keypoint_of_point[a]) {
        const auto other = keypoint_of_point[b].find(point);
        if (other == keypoint_of_point[b].end()) continue;
        FeatureMatch match;
        match.index1 = keypoint;
        match.index2 = other->second;
        if (random.Uniform() < wrong_ratio) {
          match.index2 = static_cast<int>(random.UniformInt(
              0, static_cast<int64_t>(problem.images.images[b].features.keypoints.size()) - 1));
        }
        pair.matches.push_back(match);
      }
      problem.pairs.push_back(std::move(pair));
    }
  }
  return problem;
}

testing::SyntheticSceneOptions Street(int cameras, uint64_t seed) {
  testing::SyntheticSceneOptions options;
  options.num_cameras = cameras;
  options.num_points = 600;
  options.camera_spacing_m = 1.0;
  options.pixel_noise_sigma_px = 0.5;
  options.seed = seed;
  return options;
}

// Centres after the best similarity onto the truth, and the largest error.
double MaxCenterErrorAfterSim3(const Reconstruction& r, const testing::SyntheticScene& scene) {
  std::vector<Eigen::Vector3d> estimated, truth;
  for (size_t i = 0; i < r.images.size(); ++i) {
    if (!r.images[i].registered) continue;
    estimated.push_back(CameraCenterInWorld(r.images[i].cam_from_world));
    truth.push_back(CameraCenterInWorld(scene.cam_from_world[i]));
  }
  const std::optional<Sim3d> aligned = EstimateSim3(estimated, truth);
  if (!aligned) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (size_t i = 0; i < estimated.size(); ++i) {
    worst = std::max(worst, (*aligned * estimated[i] - truth[i]).norm());
  }
  return worst;
}

TEST(IncrementalSfmTest, ReconstructsAStreetFromNoisyMatches) {
  const Problem problem = MakeProblem(Street(12, 3), 3, 0.05);
  const IncrementalSfmResult result =
      RunIncrementalSfm(problem.images, problem.pairs, IncrementalSfmOptions());
  ASSERT_EQ(result.components.size(), 1u) << result.reason;
  const Reconstruction& r = result.components.front();
  EXPECT_EQ(r.NumRegistered(), 12);
  for (const ImageOutcome& outcome : result.outcomes)
    EXPECT_EQ(outcome.component, 0) << outcome.reason;
  // 0.5 px noise at f = 500 px and 10 m: a point's depth is good to a few
  // cm over a 1-3 m baseline; with ~150 points per camera the poses are far
  // better. 5 cm on a track of 11 m is a loose bound that a wrong pose
  // (metres) or a drifting scale (a cm per camera) cannot meet.
  const double worst = MaxCenterErrorAfterSim3(r, problem.scene);
  std::cout << "[ measured ] 12 cameras, " << r.points.size() << " points, worst centre error "
            << worst << " m after a similarity, mean reprojection error "
            << result.reports.front().mean_error_px << " px\n";
  EXPECT_LT(worst, 0.05);
  // Wrong matches do not make points: each point's keypoints are one
  // scene point, except for the few a wrong match lands within 4 px of
  // the right place by chance.
  size_t consistent = 0;
  for (const auto& [id, point] : r.points) {
    std::map<int, int> votes;
    for (const ImageObservation& o : point.track) {
      ++votes[problem.point_of_keypoint[static_cast<size_t>(o.image)]
                                       [static_cast<size_t>(o.keypoint)]];
    }
    consistent += votes.size() == 1 ? 1 : 0;
  }
  EXPECT_GE(consistent, 0.99 * static_cast<double>(r.points.size()));
  EXPECT_GT(r.points.size(), 400u);
  // The mean error after the last adjustment is the noise's: the mean of a
  // 2-D Gaussian's radius is sigma * sqrt(pi / 2) = 0.63 px, a little less
  // after fitting.
  EXPECT_LT(result.reports.front().mean_error_px, 0.7);
  EXPECT_GT(result.reports.front().mean_error_px, 0.4);
}

TEST(IncrementalSfmTest, KeepsDisconnectedPartsAsComponentsLargestFirst) {
  // Two streets with no match between them: 5 + 8 images.
  Problem first = MakeProblem(Street(5, 11), 2, 0.0);
  const Problem second = MakeProblem(Street(8, 12), 2, 0.0, 5);
  const int offset = static_cast<int>(first.images.images.size());
  for (const ReconstructionImage& image : second.images.images)
    first.images.images.push_back(image);
  for (ImagePair pair : second.pairs) {
    pair.image1 += offset;
    pair.image2 += offset;
    first.pairs.push_back(pair);
  }
  const IncrementalSfmResult result =
      RunIncrementalSfm(first.images, first.pairs, IncrementalSfmOptions());
  ASSERT_EQ(result.components.size(), 2u);
  EXPECT_EQ(result.reports[0].images, 8);
  EXPECT_EQ(result.reports[1].images, 5);
  for (size_t i = 0; i < result.outcomes.size(); ++i) {
    EXPECT_EQ(result.outcomes[i].component, static_cast<int>(i) < offset ? 1 : 0) << i;
  }
  // The same inputs and seed give the same reconstruction.
  const IncrementalSfmResult again =
      RunIncrementalSfm(first.images, first.pairs, IncrementalSfmOptions());
  ASSERT_EQ(again.components.size(), 2u);
  for (size_t i = 0; i < result.components[0].images.size(); ++i) {
    const Rigid3d& a = result.components[0].images[i].cam_from_world;
    const Rigid3d& b = again.components[0].images[i].cam_from_world;
    EXPECT_EQ(a.translation, b.translation);
    EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs());
  }
}

TEST(IncrementalSfmTest, NoInitialPairIsAReasonNotAnError) {
  Problem problem = MakeProblem(Street(4, 5), 1, 0.0);
  for (ImagePair& pair : problem.pairs) pair.matches.resize(20);  // below init_min_inliers
  const IncrementalSfmResult result =
      RunIncrementalSfm(problem.images, problem.pairs, IncrementalSfmOptions());
  EXPECT_TRUE(result.components.empty());
  EXPECT_NE(result.reason.find("50 matches"), std::string::npos) << result.reason;
  for (const ImageOutcome& outcome : result.outcomes) EXPECT_EQ(outcome.component, -1);
}

TEST(IncrementalSfmTest, RefusesBadPairsAndOptions) {
  Problem problem = MakeProblem(Street(3, 5), 1, 0.0);
  problem.pairs.front().image2 = 7;
  EXPECT_THROW(RunIncrementalSfm(problem.images, problem.pairs, IncrementalSfmOptions()),
               std::invalid_argument);
  IncrementalSfmOptions bad;
  bad.min_registration_inliers = 2;
  EXPECT_THROW(bad.Check(), ConfigError);
}

}  // namespace
}  // namespace bimodal
