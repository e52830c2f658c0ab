// Matching and geometric verification on the Oxford "graf" wall, against
// the ground-truth homographies. Issue 5 asks that at least 90% of the
// verified matches of pairs 1-2, 1-3 and 1-4 agree with H within 3 px.
// At 40 degrees (1-4) GRIC alone prefers F, which on a plane is degenerate
// and keeps false matches near their epipolar lines; the homography's share
// of F's inliers (COLMAP's planar test, VerifyOptions::planar_inlier_ratio)
// picks the plane there. Verification must also keep at least 95% of the
// raw matches that agree with H.
#include <fstream>
#include <iostream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "mapper/verify.h"
#include "tests/helpers/test_data.h"

namespace bimodal {
namespace {

Eigen::Matrix3d ReadHomography(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix3d h;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) in >> h(r, c);
  }
  EXPECT_TRUE(in) << path;
  return h;
}

TEST(VerifyRealDataTest, GrafVerifiedMatchesAgreeWithTheHomography) {
  BIMODAL_REQUIRE_DATA("vision/graf");
  const auto features_of = [](int n) {
    const cv::Mat image = cv::imread(
        testing::DataPath("vision/graf/img" + std::to_string(n) + ".png"), cv::IMREAD_GRAYSCALE);
    EXPECT_FALSE(image.empty());
    return ExtractGridSift(image, GridSiftOptions());
  };
  const Features first = features_of(1);
  for (const int n : {2, 3, 4}) {
    const Features other = features_of(n);
    const Eigen::Matrix3d h =
        ReadHomography(testing::DataPath("vision/graf/H1to" + std::to_string(n) + "p"));
    const std::vector<FeatureMatch> matches =
        MatchDescriptors(first.descriptors, other.descriptors, MatchOptions());
    const VerifiedMatches verified =
        VerifyMatches(first, other, matches, nullptr, nullptr, VerifyOptions());
    const auto agrees = [&](const FeatureMatch& m) {
      const Keypoint& a = first.keypoints[static_cast<size_t>(m.index1)];
      const Keypoint& b = other.keypoints[static_cast<size_t>(m.index2)];
      const Eigen::Vector3d mapped = h * Eigen::Vector3d(a.x, a.y, 1.0);
      return (mapped.hnormalized() - Eigen::Vector2d(b.x, b.y)).norm() <= 3.0;
    };
    int agreeing_matches = 0, agreeing_inliers = 0;
    for (const FeatureMatch& m : matches) agreeing_matches += agrees(m) ? 1 : 0;
    for (const FeatureMatch& m : verified.inliers) agreeing_inliers += agrees(m) ? 1 : 0;
    std::cout << "[ measured ] graf 1-" << n << ": " << first.keypoints.size() << " and "
              << other.keypoints.size() << " features, " << matches.size() << " matches ("
              << agreeing_matches << " within 3 px of H), " << verified.inliers.size()
              << " verified (" << agreeing_inliers << " within 3 px)\n";
    ASSERT_TRUE(verified.linked()) << verified.reason;
    const double share = static_cast<double>(agreeing_inliers) / verified.inliers.size();
    EXPECT_GE(share, 0.9) << "1-" << n;  // the target
    EXPECT_GE(agreeing_inliers, 0.95 * agreeing_matches) << "1-" << n;
  }
}

}  // namespace
}  // namespace bimodal
