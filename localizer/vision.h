// The localizer's vision half (issue 7): one shot placed in a map.
//
//   features   grid SIFT of the shot (shared/features), detected at most
//              `max_image_size` pixels on the longer side (keypoints in full
//              resolution pixels), with the map's own feature options
//   retrieval  signature distances -> a probability over key frames (retrieval.h)
//   matching   the shot's descriptors against the map's landmarks (those of
//              the key frames in the search area, when there is one) through
//              the map's descriptor index (landmark_index.h), Lowe's ratio test
//   places     the `max_places` key frames most matches vote for (a match
//              votes for each key frame seeing its landmark), each with its
//              covisible neighbours; a place's retrieval mass is the sum of
//              its key frames' retrieval probabilities
//   pose       per candidate place: P3P RANSAC on that place's 2D-3D matches, robust
//              refinement (with the shot's k1, and its focal length when it is
//              a guess, unless its intrinsics came from a file) and the 6x6
//              covariance (shared/estimators); two
//              places sharing at least `same_place_overlap` of the smaller
//              one's inlier landmarks are one place (their matches pooled,
//              the pose estimated again)
//   decision   each posed place gets the probability
//                p_i ∝ retrieval mass_i x exp((inliers_i - max inliers) / kappa),
//              kappa = `inlier_temperature` (an inlier count is evidence: ten
//              more inliers weigh e times more). The best is accepted unless
//              it has fewer than `min_inliers`, no covariance, lies outside
//              the map's area, or a rival place is nearly as probable
//              (`ambiguity_ratio`): a place whose camera centre is not the
//              best's within their covariances and registration errors
//              (`same_position_gate`); places that agree with the best (the
//              same spot seen in two map components, registered apart by
//              their geotags) add their probability to its side;
//              then vision is rejected with the reason, and the places are
//              still listed for the fusion to weigh.
//
// The map is never changed.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "localizer/landmark_index.h"
#include "localizer/retrieval.h"
#include "localizer/shot.h"
#include "shared/estimators/absolute_pose.h"
#include "shared/features/grid_sift.h"
#include "shared/features/signature.h"
#include "shared/map/map.h"
#include "shared/tables/shots.h"

namespace bimodal {

struct VisionOptions {
  // Longest side the shot's features are detected at; 0 keeps full size.
  // 1024 by measurement on fountain-P11 (3072 x 2048 shots, steady state per
  // shot): 800 px 0.20 s, 3.5/2.8 mm; 1024 px 0.31 s, 4.3/2.7 mm; 1600 px
  // 0.59 s, 3.7/2.4 mm; full size 4.1 s, 3.6/2.3 mm. The map's error, not
  // the shot's resolution, dominates from 800 px up; 1024 keeps a margin
  // for small or distant detail (and is one of the paper's resolutions).
  int max_image_size = 1024;
  RetrievalOptions retrieval;
  int max_places = 5;            // most voted key frames tried as places
  int covisible_neighbours = 2;  // key frames sharing most landmarks, added to a place
  LandmarkIndexOptions index;
  double ratio = 0.8;  // Lowe's ratio test
  // RANSAC threshold and refinement in pixels of the detection scale (scaled
  // up with the shot when it is detected smaller).
  AbsolutePoseOptions pose;
  int min_inliers = 20;
  double inlier_temperature = 10.0;  // kappa above
  double ambiguity_ratio = 0.5;      // a rival's probability / the best side's to reject
  // Two posed places agree when the squared Mahalanobis distance between
  // their camera centres, under the sum of their centre covariances and
  // registration variances, is at most this: 11.34, chi-square with 3
  // degrees of freedom at 99%. Lund (phone shots held out of a 3-component
  // map registered by phone GPS): shot 05's two places, 1.7 m apart in
  // components with 3.9 and 3.8 m registration rms, were "ambiguous" before.
  double same_position_gate = 11.34;
  double same_place_overlap = 0.3;  // shared inlier landmarks / the smaller set
  // The map's area: the box of key-frame centres and the 2nd-98th percentile
  // of landmarks, grown by this fraction of its diagonal on every side.
  double area_margin = 0.25;
  // The registration error added to a pose's covariance: the key frames'
  // own where they have one (maps of format 1.1), else the map's
  // registration_rms; false takes the map's one registration_rms everywhere
  // (for comparison; after `mapper align` it is the RMS over every common
  // key frame, no longer over the inliers alone as before format 1.1).
  bool key_frame_registration_errors = true;
  // Self-calibration of a shot whose intrinsics are not from a file
  // (RefinePoseAndIntrinsics): k1 refined with each place's pose, and the
  // focal length too where it is a guess (the map's camera or the 60-degree
  // default), under Gaussian priors about the shot's camera.
  // An EXIF focal length is held (exif_focal_sigma 0): the sample's 25
  // placed shots (EXIF exact, k1 -0.05 rendered, `localizer vision` on the
  // quick every-frame map, aligned) had a median centre error of 0.160 m
  // and a 95th percentile of 0.365 m with the intrinsics as given; 0.101
  // and 0.320 m with k1 refined (median -0.047, quartiles -0.049 and
  // -0.045, extremes -0.072 and -0.015) and the focal length held; 0.124 and 0.412 m with the focal
  // length refined too at sigma 2%, which bent one shot's by 7.6% (6 sigmas) to the map's own
  // errors and moved it 1.04 m. k1 of a phone's processed photo is within a few tenths of 0.
  bool refine_intrinsics = true;
  double exif_focal_sigma = 0.0;      // relative; 0 holds it
  double guessed_focal_sigma = 0.15;  // intrinsics from the map's camera or the default
  double k1_sigma = 0.1;
  uint64_t seed = 1;

  void Check() const;  // throws ConfigError naming the field
};

struct VisualPlace {
  std::vector<size_t> key_frames;  // indices into Map::key_frames; the first most voted for
  // Log of the retrieval mass of its key frames (each key frame's counted in
  // the first place holding it); kept in logs as far key frames' underflow.
  double log_retrieval_mass = -std::numeric_limits<double>::infinity();
  size_t num_matches = 0;                // 2D-3D matches to its landmarks
  AbsolutePoseResult pose;               // cam_from_world = cam_from_map
  std::vector<size_t> inlier_landmarks;  // indices into Map::landmarks
  double probability = 0.0;              // among the posed places (0 when not posed)
  bool inside_area = true;
  // Whether its camera centre agrees with the best place's (the best's own: true).
  bool agrees_with_best = false;
  // The map's registration error where the place lies, spread evenly over
  // the three axes (map units^2 on each): the mean of the squared
  // registration errors of the key frames seeing its inliers, one term per
  // observation (so the frames that see most of it count most), or the map's
  // registration_rms squared where none of them has one.
  double registration_variance = 0.0;
  // The shot's camera as this pose refined it (refined = false: as given).
  RefinedIntrinsics intrinsics;

  double retrieval_probability() const { return std::exp(log_retrieval_mass); }
};

struct VisionTimings {
  double features = 0.0, retrieval = 0.0, matching = 0.0, ransac = 0.0, refinement = 0.0,
         total = 0.0;  // seconds
};

struct VisionResult {
  bool accepted = false;
  std::string reason;  // why rejected; a summary when accepted
  int width = 0, height = 0;
  double detection_scale = 1.0;  // full-resolution pixels per detection pixel
  size_t num_features = 0;
  size_t num_matches = 0;
  RetrievalResult retrieval;
  std::vector<VisualPlace> places;  // posed ones first, by decreasing probability
  // Of places[0] when it was posed (accepted or not):
  Rigid3d cam_from_map;
  Eigen::Vector3d position_in_map = Eigen::Vector3d::Zero();
  // The pose's (from the inliers) plus the place's registration variance on
  // each axis; map units^2. The registration errors of a geotagged map
  // include the GPS noise of its tags, so this errs on the large side there.
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  // places[0]'s registration variance (map units^2 on each axis).
  double registration_variance = 0.0;
  // Of the optical axis: clockwise from the map's +y, and above its x-y
  // plane. True heading and pitch when the map is geo-registered (ENU); in a
  // map's own frame they mean only what its axes mean.
  double heading_deg = 0.0;
  double pitch_deg = 0.0;
  double accuracy = 0.0;  // horizontal radius holding the truth with 95% (map units)
  std::vector<double> landmark_distances;  // to the inliers, ascending (the paper's L_A, ...)
  std::vector<Keypoint> shot_keypoints;    // for the debug image
  std::vector<std::pair<int, size_t>> inlier_matches;  // (shot keypoint, landmark)
  VisionTimings timings;
};

// Feature and signature options as the map was built with (its build
// parameters; the defaults where it does not record them).
// A broken record throws InputError(map_name, 0, "build.parameters.<name>").
GridSiftOptions FeatureOptionsOfMap(const Map& map, const std::string& map_name = "map");
SignatureOptions SignatureOptionsOfMap(const Map& map, const std::string& map_name = "map");

class VisionLocalizer {
 public:
  // Builds the descriptor index and the covisibility of key frames; keeps a
  // reference to `map`, which must outlive it. `map_name` (its file) names
  // the map in errors about its build records (InputError).
  VisionLocalizer(const Map& map, const VisionOptions& options,
                  const std::string& map_name = "map");

  // Throws only on a broken option; a shot that cannot be placed is a
  // rejected result with its reason.
  VisionResult Localize(const Shot& shot) const;
  // With a search area for this shot (from the radio estimate).
  VisionResult Localize(const Shot& shot, const std::optional<SearchArea>& area) const;

  const Map& map() const { return map_; }

 private:
  struct Area {
    Eigen::Vector3d min, max;
  };
  VisualPlace PosePlace(const Camera& camera, const std::vector<Keypoint>& keypoints,
                        const std::vector<LandmarkMatch>& matches,
                        const std::vector<char>& in_place, const AbsolutePoseOptions& pose,
                        const IntrinsicsPrior* prior, uint64_t seed) const;
  // The prior of a shot's intrinsics, or nullopt when they are calibrated
  // (from a file) or refine_intrinsics is off.
  std::optional<IntrinsicsPrior> PriorOf(const Shot& shot) const;
  // VisualPlace::registration_variance of a place with these inliers.
  double RegistrationVariance(const std::vector<size_t>& landmarks) const;

  const Map& map_;
  VisionOptions options_;
  GridSiftOptions features_;
  SignatureOptions signature_;
  LandmarkIndex index_;
  std::vector<std::vector<size_t>> landmarks_of_frame_;  // indices into Map::landmarks
  std::vector<std::vector<size_t>> frames_of_landmark_;  // indices into Map::key_frames
  std::vector<std::vector<size_t>> neighbours_;          // covisible key frames, most first
  Area area_;
  double registration_rms_ = 0.0;  // map units; where no key frame has its own error
};

// The vision result as the JSON of FORMATS.md ("Localization result"): the
// top level "location", "accuracy", "covariance_enu" and "pose" when
// accepted ("location" only for a geo-registered map), and "vision" with the
// status, reason, retrieval, places and timings.
// `record` (the shots CSV row) supplies report_id, track_id and time_s.
nlohmann::json VisionResultJson(const Map& map, const Shot& shot, const VisionResult& result,
                                const ShotRecord* record);

}  // namespace bimodal
