// The map: what the mapper builds and the localizer matches shots against.
//
// Frames: "map" is the reconstruction's frame. When the map is geo-registered
// (`origin` set) the map frame IS the local ENU frame about `origin` (x east,
// y north, z up, metres); otherwise it is the reconstruction's own frame, with
// arbitrary scale. Poses are cam_from_map; keypoints are in pixels of the key
// frame's camera (OpenCV convention: (0, 0) is the centre of the top-left pixel).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/camera/camera.h"
#include "shared/geodesy/geodesy.h"
#include "shared/geometry/rigid3.h"

namespace bimodal {

// Descriptors, one row per feature (SIFT: 128 bytes; RootSIFT is quantised to
// bytes the same way COLMAP does).
using DescriptorMatrix = Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct MapCamera {
  uint32_t camera_id = 0;
  Camera camera;
};

struct Keypoint {
  float x = 0.0f;            // pixels
  float y = 0.0f;            // pixels
  float scale = 0.0f;        // pixels (SIFT size)
  float orientation = 0.0f;  // radians
};

// A geotag attached to a frame: where GPS put the camera, and how well.
struct Geotag {
  Geodetic position;
  double accuracy_m = 0.0;  // 1-sigma horizontal; 0 = unknown
  bool interpolated = false;
};

struct KeyFrame {
  uint32_t frame_id = 0;
  std::string name;  // image file name, or "frame-<index>" for video
  uint32_t camera_id = 0;
  Rigid3d cam_from_map;
  std::optional<Geotag> geotag;
  std::vector<Keypoint> keypoints;
  DescriptorMatrix descriptors;  // keypoints.size() rows, or none (imported models)
  // Landmark observed by each keypoint, or kNoLandmark.
  std::vector<uint64_t> landmark_ids;
  std::vector<uint8_t> signature;  // retrieval signature (layout owned by shared/features)
  // Distance, in map units, from this key frame's centre to the position the
  // map was registered to (its geotag after `mapper build`, its pose in the
  // reference after `mapper align`): how far the map is off the world here.
  // Unset where nothing was registered to (no geotag, not in the reference).
  std::optional<double> registration_error;
};

inline constexpr uint64_t kNoLandmark = UINT64_MAX;
inline constexpr double kUnknownReprojectionError = -1.0;

struct Observation {
  uint32_t frame_id = 0;
  uint32_t keypoint_index = 0;
};

struct Landmark {
  uint64_t landmark_id = 0;
  Eigen::Vector3d position_in_map = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb = {0, 0, 0};
  // Mean, after bundle adjustment; kUnknownReprojectionError (-1, COLMAP's
  // value for "not computed") when unknown.
  double reprojection_error_px = 0.0;
  std::vector<uint8_t> descriptor;  // representative descriptor (e.g. the medoid)
  std::vector<Observation> observations;
};

struct InputRecord {
  std::string name;  // as given on the command line
  uint64_t size_bytes = 0;
  uint32_t crc32 = 0;
};

// No build time is recorded: the same inputs and options give the same map,
// byte for byte.
// A BuildInfo parameter: the RMS distance, in map units, between the key
// frames' centres and the positions the map was registered to (geotags by
// `mapper build`, a reference model by `mapper align`): how far the map's
// frame may be from the world's, which a position found in the map inherits.
inline constexpr const char* kRegistrationRmsParameter = "registration_rms";

struct BuildInfo {
  std::string project_version;
  std::map<std::string, std::string> parameters;  // option name -> value as text
  std::vector<InputRecord> inputs;
};

struct Map {
  std::optional<Geodetic> origin;  // set when geo-registered: map frame == ENU about it
  std::vector<MapCamera> cameras;
  std::vector<KeyFrame> key_frames;
  std::vector<Landmark> landmarks;
  BuildInfo build;

  const MapCamera* FindCamera(uint32_t camera_id) const;
  const KeyFrame* FindKeyFrame(uint32_t frame_id) const;
  const Landmark* FindLandmark(uint64_t landmark_id) const;

  // Throws InputError(origin_name, 0, field, ...) on a broken invariant:
  // duplicate ids, a key frame with an unknown camera, keypoint/descriptor
  // count mismatch, an observation of an unknown frame or keypoint, a
  // non-finite pose or position, a negative or non-finite registration error,
  // an invalid camera or origin.
  void Check(const std::string& origin_name) const;
};

}  // namespace bimodal
