// Geometric verification of descriptor matches between two frames: the
// matches consistent with one epipolar geometry (RANSAC), essential when
// both cameras are known (the geometry core's five-point relative pose),
// fundamental when they are not (OpenCV's USAC with MAGSAC++ scoring); a
// homography instead where the scene is planar or the camera only turned.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "shared/camera/camera.h"
#include "shared/features/grid_sift.h"
#include "shared/features/matching.h"

namespace bimodal {

struct VerifyOptions {
  double max_error_px = 2.0;  // epipolar error for an inlier (Sampson, pixels)
  // Uncalibrated pairs also fit a homography (transfer error up to this) and
  // keep its inliers where Torr's GRIC prefers it to F (planar scenes, pure
  // rotations).
  double homography_error_px = 3.0;
  // ... or where the homography's inliers include at least this share of
  // F's (COLMAP's max_H_inlier_ratio, 0.8).
  double planar_inlier_ratio = 0.8;
  int min_inliers = 15;  // fewer: the pair is not linked
  double confidence = 0.9999;
  int max_iterations = 10000;
  uint64_t seed = 1;
  void Check() const;
};

struct VerifiedMatches {
  std::string model;                  // "essential", "fundamental" or "homography"
  std::vector<FeatureMatch> inliers;  // the matches the model keeps
  int candidates = 0;                 // matches given
  std::string reason;                 // why the pair is not linked; empty when it is
  bool linked() const { return reason.empty(); }
};

// `cameras` null: uncalibrated (fundamental matrix). Deterministic in the seed.
VerifiedMatches VerifyMatches(const Features& features1, const Features& features2,
                              const std::vector<FeatureMatch>& matches, const Camera* camera1,
                              const Camera* camera2, const VerifyOptions& options);

}  // namespace bimodal
