// Incremental structure from motion over the key frames (issue 6), in the
// shape of COLMAP's incremental mapper (Schoenberger and Frahm 2016):
//
//   1. Initial pair: of the verified pairs with at least init_min_inliers,
//      sequential before loop candidates and each in order of inliers, the first whose relative
//      pose (five-point RANSAC, shared/estimators/two_view.h) has a median triangulation angle of
//      at least init_min_angle_deg; its inliers are triangulated and the two views bundle-adjusted.
//   2. Next image: the unregistered image that sees the most triangulated
//      points through its verified matches; P3P RANSAC with refinement
//      (shared/estimators/absolute_pose.h), on the matches of sequential
//      pairs first and on loop pairs too only when those fail. Candidates
//      are tried in that order until one registers.
//   3. Triangulation of the new image's matches to registered images
//      (angle, cheirality and reprojection checks), continuing existing
//      tracks where the match already has a point.
//   4. Local bundle adjustment of the new image and the registered images
//      sharing most points with it; then outlier filtering (reprojection
//      error, triangulation angle).
//   5. Global bundle adjustment every global_ba_every registrations and at
//      the end, then retriangulation of every registered image (matches that
//      failed earlier may pass with better poses), a last global adjustment
//      and filtering.
//   When no image registers any more, the component is closed and a new one
//   starts from the remaining images, while an initial pair remains.
//
// The world frame of each component is its own (the initial pair's first
// image at the origin, unit distance to the second, before adjustment).
#pragma once

#include <string>
#include <vector>

#include "mapper/bundle_adjustment.h"
#include "mapper/reconstruction.h"
#include "shared/estimators/absolute_pose.h"
#include "shared/estimators/triangulation.h"
#include "shared/estimators/two_view.h"
#include "shared/features/matching.h"

namespace bimodal {

struct IncrementalSfmOptions {
  TwoViewOptions two_view = [] {
    TwoViewOptions defaults;
    defaults.max_error_px = 2.0;
    return defaults;
  }();
  int init_min_inliers = 50;
  double init_min_angle_deg = 5.0;
  // When no pair reaches it (forward motion), the first component may start
  // from a pair of at least this median angle.
  double init_fallback_angle_deg = 1.0;
  // An initial pair whose inliers one homography explains beyond this share
  // is a plane (a facade, the street's end) and is passed over.
  double init_max_planar_share = 0.8;
  AbsolutePoseOptions absolute_pose;  // P3P RANSAC at 4 px, Huber refinement
  int min_registration_inliers = 15;
  TriangulationOptions triangulation;  // 1.5 degrees, 4 px
  double filter_max_error_px = 4.0;    // after each adjustment
  double filter_min_angle_deg = 1.0;   // a point's largest ray angle, after each adjustment
  int local_ba_images = 6;             // the new image and this many - 1 neighbours
  int global_ba_every = 10;            // registrations between global adjustments
  BundleAdjustmentOptions bundle_adjustment;
  int min_component_images = 3;  // smaller components free their images for later ones
  uint64_t seed = 1;
  void Check() const;  // throws ConfigError naming the field
};

// Verified matches between two images of the reconstruction (indices into
// Reconstruction::images; FeatureMatch::index1 is a keypoint of image1).
struct ImagePair {
  int image1 = 0, image2 = 0;
  std::vector<FeatureMatch> matches;
  // A loop candidate (found by retrieval, not by sequence): registration
  // uses it only when the sequential pairs cannot place the image.
  bool loop = false;
};

struct ImageOutcome {
  int component = -1;  // -1: not registered
  std::string reason;  // how it was registered, or why not
};

struct SfmComponentReport {
  int initial_image1 = 0, initial_image2 = 0;
  double initial_angle_deg = 0.0;
  int images = 0;
  size_t points = 0;
  double mean_error_px = 0.0;  // over all observations, after the last adjustment
  int local_adjustments = 0, global_adjustments = 0;
};

struct IncrementalSfmResult {
  // Each a copy of the input with its own registered images and points,
  // largest first (by registered images, then points).
  std::vector<Reconstruction> components;
  std::vector<SfmComponentReport> reports;  // per component, same order
  std::vector<ImageOutcome> outcomes;       // per image
  std::string reason;                       // when there is no component at all
};

// `images`: the camera and the images with their features, none registered.
// Progress (images registered) goes to stderr. Throws ConfigError on bad
// options, std::invalid_argument on a pair naming an unknown image or keypoint.
IncrementalSfmResult RunIncrementalSfm(const Reconstruction& images,
                                       const std::vector<ImagePair>& pairs,
                                       const IncrementalSfmOptions& options);

// Removes observations reprojecting worse than max_error_px and points whose
// largest triangulation angle is below min_angle_deg, among the points
// observed by `images` (empty: all points). Returns the observations removed.
size_t FilterPoints(Reconstruction* reconstruction, const std::vector<int>& images,
                    double max_error_px, double min_angle_deg);

}  // namespace bimodal
