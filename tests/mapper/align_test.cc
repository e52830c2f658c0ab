// AlignMap: every key frame keeps its distance to the reference, inlier or
// not, and the map's registration_rms is their RMS, while the fit's own
// rms_error stays over the inliers.
#include "mapper/align.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "shared/map/map.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

// A key frame looking along +y from `centre`.
KeyFrame FrameAt(uint32_t id, const Eigen::Vector3d& centre) {
  KeyFrame frame;
  frame.frame_id = id;
  frame.name = "frame-" + std::to_string(id);
  frame.camera_id = 1;
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  frame.cam_from_map = Rigid3d(rotation, -(rotation * centre));
  return frame;
}

TEST(AlignTest, EveryCommonKeyFrameKeepsItsDistanceToTheReference) {
  // Six reference frames around a square; the map is the same frames at half
  // the scale and shifted, with frame 5 placed 3 m (reference units) off,
  // frame 6 absent from the reference.
  const Eigen::Vector3d centres[] = {{0, 0, 1.5},   {10, 0, 1.5},  {20, 0, 1.5},
                                     {20, 10, 1.5}, {20, 20, 1.5}, {10, 20, 1.5}};
  Map reference, map;
  for (uint32_t i = 0; i < 6; ++i) {
    reference.key_frames.push_back(FrameAt(i, centres[i]));
    Eigen::Vector3d in_map = 0.5 * centres[i] + Eigen::Vector3d(100, -50, 3);
    if (i == 5) in_map.x() += 1.5;  // 3 m in the reference's units
    map.key_frames.push_back(FrameAt(i, in_map));
  }
  map.key_frames.push_back(FrameAt(6, {0, 0, 0}));
  map.key_frames.back().registration_error = 7.0;  // from an earlier registration
  AlignOptions options;
  options.max_error = 1.0;
  const AlignResult result = AlignMap(reference, "reference", options, &map);
  EXPECT_EQ(result.common_images, 6);
  EXPECT_EQ(result.inliers, 5);
  EXPECT_NEAR(result.reference_from_map.scale, 2.0, 1e-9);
  EXPECT_LT(result.rms_error, 1e-9);  // the five inliers fit exactly
  for (uint32_t i = 0; i < 5; ++i) {
    ASSERT_TRUE(map.key_frames[i].registration_error.has_value()) << i;
    EXPECT_NEAR(*map.key_frames[i].registration_error, 0.0, 1e-9) << i;
  }
  ASSERT_TRUE(map.key_frames[5].registration_error.has_value());
  EXPECT_NEAR(*map.key_frames[5].registration_error, 3.0, 1e-9);
  EXPECT_FALSE(map.key_frames[6].registration_error.has_value());  // not in the reference
  // The RMS over all six common frames: 3 / sqrt(6).
  EXPECT_NEAR(result.registration_rms, 3.0 / std::sqrt(6.0), 1e-9);
  const std::optional<double> recorded =
      ParseDouble(map.build.parameters.at(kRegistrationRmsParameter));
  ASSERT_TRUE(recorded.has_value());
  EXPECT_NEAR(*recorded, 3.0 / std::sqrt(6.0), 1e-9);
}

}  // namespace
}  // namespace bimodal
