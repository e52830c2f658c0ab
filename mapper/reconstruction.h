// The mapper's working model while it reconstructs (issue 6): images (the
// key frames, later every frame) with their features and poses, one camera
// shared by all of them (one video), and 3D points with their tracks.
// Incremental SfM, bundle adjustment and geo-registration all act on it; it
// becomes a Map (shared/map/map.h) at the end.
//
// Conventions: poses are cam_from_world (shared/geometry/rigid3.h); "world"
// is the reconstruction's own frame until geo-registration makes it ENU
// metres about an origin. Keypoints are pixels of the camera (camera.h).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/camera/camera.h"
#include "shared/features/grid_sift.h"
#include "shared/geometry/rigid3.h"

namespace bimodal {

inline constexpr int64_t kNoPoint = -1;

struct ImageObservation {
  int image = 0;     // index into Reconstruction::images
  int keypoint = 0;  // index into that image's features
};

struct ReconstructionImage {
  int frame = 0;     // index of the frame in the input sequence
  std::string name;  // frame name (image file name or "frame-<index>")
  Features features;
  bool registered = false;
  Rigid3d cam_from_world;
  std::vector<int64_t> point_of_keypoint;  // per keypoint: a point id or kNoPoint
  // A position prior for the camera centre in the world frame (geotags after
  // geo-registration), with its 1-sigma horizontal and vertical accuracy.
  std::optional<Eigen::Vector3d> prior_center;
  double prior_sigma_horizontal_m = 0.0;
  double prior_sigma_vertical_m = 0.0;
};

struct ReconstructionPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::vector<ImageObservation> track;
  double mean_error_px = -1.0;  // after the last bundle adjustment; -1 unknown
};

struct Reconstruction {
  Camera camera;               // shared by every image
  bool refine_camera = false;  // uncalibrated: bundle adjustment refines the intrinsics
  std::vector<ReconstructionImage> images;
  std::map<int64_t, ReconstructionPoint> points;  // by id, in creation order
  int64_t next_point_id = 0;

  // A new point observed by `track` (each keypoint must be free); its id.
  int64_t AddPoint(const Eigen::Vector3d& position, const std::vector<ImageObservation>& track);
  // Adds an observation to a point (the keypoint must be free).
  void AddObservation(int64_t point_id, const ImageObservation& observation);
  // Removes one observation; the point goes when fewer than two remain.
  void RemoveObservation(int64_t point_id, const ImageObservation& observation);
  void RemovePoint(int64_t point_id);
  // Takes an image out: its observations go (and points left with fewer
  // than two), and it is no longer registered.
  void DeregisterImage(int image);
  // Pixel of an observation.
  Eigen::Vector2d Pixel(const ImageObservation& observation) const;
  // Reprojection error of a point in one of its observations (pixels);
  // infinity when the point is behind the camera.
  double ReprojectionError(const ReconstructionPoint& point,
                           const ImageObservation& observation) const;
  int NumRegistered() const;
};

}  // namespace bimodal
