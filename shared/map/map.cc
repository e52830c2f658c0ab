#include "shared/map/map.h"

#include <cmath>
#include <string>
#include <unordered_map>

#include "shared/util/error.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

// Ids are usually stored sorted (the mapper assigns them in order and the map
// file keeps the order), so a bisection finds them in O(log n); when it misses,
// a linear scan covers vectors that are not sorted. The bisection is written
// out because std::lower_bound on an unsorted range breaks its precondition.
template <typename Element, typename Id, typename GetId>
const Element* FindById(const std::vector<Element>& elements, Id id, GetId get_id) {
  size_t low = 0;
  size_t high = elements.size();
  while (low < high) {
    const size_t middle = low + (high - low) / 2;
    const Id middle_id = get_id(elements[middle]);
    if (middle_id == id) return &elements[middle];
    if (middle_id < id) {
      low = middle + 1;
    } else {
      high = middle;
    }
  }
  for (const Element& element : elements) {
    if (get_id(element) == id) return &element;
  }
  return nullptr;
}

std::string Indexed(const std::string& name, size_t index) {
  return name + "[" + std::to_string(index) + "]";
}

// Runs a lower layer's check (which names its own fields, e.g. "lat") and
// prefixes the field with where the value sits in the map ("origin.lat").
template <typename CheckFunction>
void CheckNested(const std::string& origin_name, const std::string& prefix, CheckFunction check) {
  try {
    check();
  } catch (const InputError& error) {
    const std::string field = error.field().empty() ? prefix : prefix + "." + error.field();
    throw InputError(origin_name, 0, field, error.message());
  }
}

bool IsFinite(const Eigen::Vector3d& vector) { return vector.allFinite(); }

void CheckPose(const Rigid3d& pose, const std::string& origin_name, const std::string& field) {
  if (!pose.rotation.coeffs().allFinite() || !IsFinite(pose.translation)) {
    throw InputError(origin_name, 0, field, "pose is not finite");
  }
  // A quaternion far from unit length is not a rotation; the tolerance only
  // absorbs rounding from composing poses.
  if (std::abs(pose.rotation.norm() - 1.0) > 1e-6) {
    throw InputError(
        origin_name, 0, field,
        "rotation is not a unit quaternion (norm " + std::to_string(pose.rotation.norm()) + ")");
  }
}

void CheckGeotag(const Geotag& geotag, const std::string& origin_name, const std::string& field) {
  CheckNested(origin_name, field, [&] { CheckGeodetic(geotag.position, origin_name); });
  if (!std::isfinite(geotag.accuracy_m) || geotag.accuracy_m < 0.0) {
    throw InputError(origin_name, 0, field + ".accuracy_m",
                     "accuracy must be finite and >= 0 (0 = unknown)");
  }
}

using IdIndex = std::unordered_map<uint64_t, size_t>;

IdIndex CheckCameras(const std::vector<MapCamera>& cameras, const std::string& origin_name) {
  IdIndex index;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const std::string field = Indexed("cameras", i);
    const auto [it, inserted] = index.emplace(cameras[i].camera_id, i);
    if (!inserted) {
      throw InputError(origin_name, 0, field + ".camera_id",
                       "duplicate camera id " + std::to_string(cameras[i].camera_id) +
                           " (also cameras[" + std::to_string(it->second) + "])");
    }
    CheckNested(origin_name, field + ".camera", [&] { cameras[i].camera.Check(origin_name); });
  }
  return index;
}

// Field names are built only on failure: maps hold millions of observations.
IdIndex CollectLandmarkIds(const std::vector<Landmark>& landmarks, const std::string& origin_name) {
  IdIndex index;
  index.reserve(landmarks.size());
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const uint64_t id = landmarks[i].landmark_id;
    const auto field = [&] { return Indexed("landmarks", i) + ".landmark_id"; };
    if (id == kNoLandmark) {
      throw InputError(origin_name, 0, field(), "landmark id UINT64_MAX is reserved (kNoLandmark)");
    }
    const auto [it, inserted] = index.emplace(id, i);
    if (!inserted) {
      throw InputError(origin_name, 0, field(),
                       "duplicate landmark id " + std::to_string(id) + " (also landmarks[" +
                           std::to_string(it->second) + "])");
    }
  }
  return index;
}

void CheckKeyFrameFeatures(const KeyFrame& frame, const std::string& field,
                           const IdIndex& landmark_ids, const std::string& origin_name) {
  const size_t count = frame.keypoints.size();
  for (size_t j = 0; j < count; ++j) {
    const Keypoint& keypoint = frame.keypoints[j];
    if (!std::isfinite(keypoint.x) || !std::isfinite(keypoint.y) ||
        !std::isfinite(keypoint.scale) || !std::isfinite(keypoint.orientation)) {
      throw InputError(origin_name, 0, Indexed(field + ".keypoints", j), "not finite");
    }
  }
  // No descriptors at all is valid (a model imported from COLMAP's text format,
  // which has none); otherwise one row per keypoint.
  const auto rows = static_cast<size_t>(frame.descriptors.rows());
  if (rows != 0 && rows != count) {
    throw InputError(origin_name, 0, field + ".descriptors",
                     std::to_string(rows) + " descriptor rows for " + std::to_string(count) +
                         " keypoints (expected none or one per keypoint)");
  }
  if (frame.landmark_ids.size() != count) {
    throw InputError(origin_name, 0, field + ".landmark_ids",
                     std::to_string(frame.landmark_ids.size()) + " landmark ids for " +
                         std::to_string(count) + " keypoints");
  }
  for (size_t j = 0; j < count; ++j) {
    const uint64_t id = frame.landmark_ids[j];
    if (id != kNoLandmark && landmark_ids.count(id) == 0) {
      throw InputError(origin_name, 0, Indexed(field + ".landmark_ids", j),
                       "unknown landmark id " + std::to_string(id));
    }
  }
}

IdIndex CheckKeyFrames(const std::vector<KeyFrame>& frames, const IdIndex& cameras,
                       const IdIndex& landmark_ids, const std::string& origin_name) {
  IdIndex index;
  for (size_t i = 0; i < frames.size(); ++i) {
    const KeyFrame& frame = frames[i];
    const std::string field = Indexed("key_frames", i);
    const auto [it, inserted] = index.emplace(frame.frame_id, i);
    if (!inserted) {
      throw InputError(origin_name, 0, field + ".frame_id",
                       "duplicate frame id " + std::to_string(frame.frame_id) +
                           " (also key_frames[" + std::to_string(it->second) + "])");
    }
    if (cameras.count(frame.camera_id) == 0) {
      throw InputError(origin_name, 0, field + ".camera_id",
                       "unknown camera id " + std::to_string(frame.camera_id));
    }
    CheckPose(frame.cam_from_map, origin_name, field + ".cam_from_map");
    if (frame.geotag) CheckGeotag(*frame.geotag, origin_name, field + ".geotag");
    if (frame.registration_error &&
        !(std::isfinite(*frame.registration_error) && *frame.registration_error >= 0.0)) {
      throw InputError(origin_name, 0, field + ".registration_error",
                       "not a finite distance >= 0: " + FormatShortest(*frame.registration_error));
    }
    CheckKeyFrameFeatures(frame, field, landmark_ids, origin_name);
  }
  return index;
}

void CheckObservations(const Landmark& landmark, size_t landmark_index,
                       const std::vector<KeyFrame>& frames, const IdIndex& frame_index,
                       const std::string& origin_name) {
  for (size_t j = 0; j < landmark.observations.size(); ++j) {
    const Observation& observation = landmark.observations[j];
    const auto field = [&](const char* name) {
      return Indexed(Indexed("landmarks", landmark_index) + ".observations", j) + "." + name;
    };
    const auto frame = frame_index.find(observation.frame_id);
    if (frame == frame_index.end()) {
      throw InputError(origin_name, 0, field("frame_id"),
                       "unknown frame id " + std::to_string(observation.frame_id));
    }
    const size_t num_keypoints = frames[frame->second].keypoints.size();
    if (observation.keypoint_index >= num_keypoints) {
      throw InputError(origin_name, 0, field("keypoint_index"),
                       "keypoint index " + std::to_string(observation.keypoint_index) +
                           " out of range (frame " + std::to_string(observation.frame_id) +
                           " has " + std::to_string(num_keypoints) + " keypoints)");
    }
  }
}

void CheckLandmarks(const std::vector<Landmark>& landmarks, const std::vector<KeyFrame>& frames,
                    const IdIndex& frame_index, const std::string& origin_name) {
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const Landmark& landmark = landmarks[i];
    const auto field = [&](const char* name) { return Indexed("landmarks", i) + "." + name; };
    if (!IsFinite(landmark.position_in_map)) {
      throw InputError(origin_name, 0, field("position_in_map"), "not finite");
    }
    const double error_px = landmark.reprojection_error_px;
    if (!std::isfinite(error_px) || (error_px < 0.0 && error_px != kUnknownReprojectionError)) {
      throw InputError(origin_name, 0, field("reprojection_error_px"),
                       "must be finite and >= 0, or -1 for unknown");
    }
    CheckObservations(landmark, i, frames, frame_index, origin_name);
  }
}

}  // namespace

const MapCamera* Map::FindCamera(uint32_t camera_id) const {
  return FindById(cameras, camera_id, [](const MapCamera& camera) { return camera.camera_id; });
}

const KeyFrame* Map::FindKeyFrame(uint32_t frame_id) const {
  return FindById(key_frames, frame_id, [](const KeyFrame& frame) { return frame.frame_id; });
}

const Landmark* Map::FindLandmark(uint64_t landmark_id) const {
  return FindById(landmarks, landmark_id,
                  [](const Landmark& landmark) { return landmark.landmark_id; });
}

void Map::Check(const std::string& origin_name) const {
  if (origin) CheckNested(origin_name, "origin", [&] { CheckGeodetic(*origin, origin_name); });
  const IdIndex camera_index = CheckCameras(cameras, origin_name);
  const IdIndex landmark_index = CollectLandmarkIds(landmarks, origin_name);
  const IdIndex frame_index = CheckKeyFrames(key_frames, camera_index, landmark_index, origin_name);
  CheckLandmarks(landmarks, key_frames, frame_index, origin_name);
}

}  // namespace bimodal
