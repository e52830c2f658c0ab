// Descriptor matching and geometric verification on a synthetic two-view
// scene with exact geometry: each 3D point has its own random descriptor
// (seen with a little noise in each view), 30% of the second view's
// observations are moved to random pixels (false positions with the right
// descriptor: only geometry can reject them).
#include "mapper/verify.h"

#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "shared/util/random.h"
#include "tests/helpers/synthetic_scene.h"

namespace bimodal {
namespace {

struct TwoViews {
  Features first, second;
  std::vector<int> point1, point2;  // the 3D point of each feature row
  std::set<int> moved;              // second-view rows whose position is false
  Camera camera;
};

TwoViews MakeTwoViews() {
  testing::SyntheticSceneOptions options;
  options.num_cameras = 2;
  options.num_points = 300;
  options.camera_spacing_m = 1.5;
  options.pixel_noise_sigma_px = 0.3;
  options.seed = 7;
  const testing::SyntheticScene scene = testing::MakeSyntheticScene(options);
  Random random(8);
  std::vector<DescriptorMatrix> truth(scene.points_in_world.size());
  for (auto& d : truth) {
    d = DescriptorMatrix(1, 128);
    for (int k = 0; k < 128; ++k) d(0, k) = static_cast<uint8_t>(random.UniformInt(0, 120));
  }
  TwoViews views;
  views.camera = scene.camera;
  for (const testing::SyntheticObservation& o : scene.observations) {
    Features& features = o.camera_index == 0 ? views.first : views.second;
    std::vector<int>& points = o.camera_index == 0 ? views.point1 : views.point2;
    Eigen::Vector2d pixel = o.pixel;
    if (o.camera_index == 1 && random.Uniform() < 0.3) {
      pixel = {random.Uniform(0, 639), random.Uniform(0, 479)};
      views.moved.insert(static_cast<int>(points.size()));
    }
    points.push_back(o.point_index);
    features.keypoints.push_back(
        {static_cast<float>(pixel.x()), static_cast<float>(pixel.y()), 2.0f, 0.0f});
    DescriptorMatrix d = truth[static_cast<size_t>(o.point_index)];
    for (int k = 0; k < 128; ++k) {
      d(0, k) = static_cast<uint8_t>(d(0, k) + random.UniformInt(0, 6));
    }
    features.descriptors.conservativeResize(features.descriptors.rows() + 1, 128);
    features.descriptors.row(features.descriptors.rows() - 1) = d;
    features.cells.push_back(0);
    features.responses.push_back(1.0f);
  }
  return views;
}

TEST(MatchDescriptorsTest, FindsTheSamePointsBothWays) {
  const TwoViews views = MakeTwoViews();
  const std::vector<FeatureMatch> matches =
      MatchDescriptors(views.first.descriptors, views.second.descriptors, MatchOptions());
  // Distinct random descriptors: the points seen twice are matched, each to
  // itself.
  EXPECT_GT(matches.size(), 150u);
  int wrong = 0;
  for (const FeatureMatch& m : matches) {
    wrong +=
        views.point1[static_cast<size_t>(m.index1)] != views.point2[static_cast<size_t>(m.index2)];
  }
  EXPECT_EQ(wrong, 0);
  // A descriptor set against itself shifted by one: still exact.
  MatchOptions strict;
  strict.ratio = 0.5;
  EXPECT_EQ(MatchDescriptors(views.first.descriptors, views.first.descriptors, strict).size(),
            static_cast<size_t>(views.first.descriptors.rows()));
  EXPECT_TRUE(MatchDescriptors(views.first.descriptors, DescriptorMatrix(), strict).empty());
}

TEST(VerifyMatchesTest, GeometryRejectsTheMovedPoints) {
  const TwoViews views = MakeTwoViews();
  const std::vector<FeatureMatch> matches =
      MatchDescriptors(views.first.descriptors, views.second.descriptors, MatchOptions());
  for (const bool calibrated : {true, false}) {
    const VerifiedMatches verified =
        VerifyMatches(views.first, views.second, matches, calibrated ? &views.camera : nullptr,
                      calibrated ? &views.camera : nullptr, VerifyOptions());
    ASSERT_TRUE(verified.linked()) << verified.reason;
    EXPECT_EQ(verified.model, calibrated ? "essential" : "fundamental");
    int kept_moved = 0;
    for (const FeatureMatch& m : verified.inliers) kept_moved += views.moved.count(m.index2);
    int moved = 0;
    for (const FeatureMatch& m : matches) moved += views.moved.count(m.index2);
    const int good = static_cast<int>(matches.size()) - moved;
    ASSERT_GT(moved, 30);
    // A moved point survives only within 2 px of its epipolar line: about
    // 2 x 2 px / 640 px = 0.6% of them, i.e. 0-3 of ~50 here.
    EXPECT_LE(kept_moved, 3) << calibrated;
    EXPECT_GE(static_cast<int>(verified.inliers.size()) - kept_moved, 0.95 * good) << calibrated;
  }
  // Too few matches: not linked, with the reason.
  const std::vector<FeatureMatch> few(matches.begin(), matches.begin() + 10);
  const VerifiedMatches none =
      VerifyMatches(views.first, views.second, few, nullptr, nullptr, VerifyOptions());
  EXPECT_FALSE(none.linked());
  EXPECT_NE(none.reason.find("10 matches"), std::string::npos) << none.reason;
}

}  // namespace
}  // namespace bimodal
