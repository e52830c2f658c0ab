#include "shared/map/map_summary.h"

#include <algorithm>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

namespace bimodal {
namespace {

using Json = nlohmann::ordered_json;

Json Extent(const Map& map) {
  if (map.landmarks.empty()) return nullptr;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  for (const Landmark& landmark : map.landmarks) {
    low = low.cwiseMin(landmark.position_in_map);
    high = high.cwiseMax(landmark.position_in_map);
  }
  return {{"min", {low.x(), low.y(), low.z()}}, {"max", {high.x(), high.y(), high.z()}}};
}

Json Observations(const Map& map) {
  size_t total = 0;
  size_t longest = 0;
  for (const Landmark& landmark : map.landmarks) {
    total += landmark.observations.size();
    longest = std::max(longest, landmark.observations.size());
  }
  const double mean =
      map.landmarks.empty() ? 0.0 : static_cast<double>(total) / map.landmarks.size();
  return {{"total", total}, {"mean_track_length", mean}, {"max_track_length", longest}};
}

Json KeyFrames(const Map& map) {
  size_t keypoints = 0;
  size_t with_descriptors = 0;
  size_t with_geotag = 0;
  size_t with_signature = 0;
  std::vector<double> registration_errors;
  double path_length = 0.0;
  for (size_t i = 0; i < map.key_frames.size(); ++i) {
    const KeyFrame& frame = map.key_frames[i];
    keypoints += frame.keypoints.size();
    with_descriptors += frame.descriptors.rows() > 0 ? 1 : 0;
    with_geotag += frame.geotag.has_value() ? 1 : 0;
    with_signature += frame.signature.empty() ? 0 : 1;
    if (frame.registration_error) registration_errors.push_back(*frame.registration_error);
    if (i > 0) {
      path_length += (CameraCenterInWorld(frame.cam_from_map) -
                      CameraCenterInWorld(map.key_frames[i - 1].cam_from_map))
                         .norm();
    }
  }
  Json out{{"count", map.key_frames.size()},
           {"keypoints", keypoints},
           {"with_descriptors", with_descriptors},
           {"with_geotag", with_geotag},
           {"with_signature", with_signature},
           {"path_length", path_length},
           {"with_registration_error", registration_errors.size()}};
  if (!registration_errors.empty()) {
    std::sort(registration_errors.begin(), registration_errors.end());
    const size_t n = registration_errors.size();
    out["registration_error_median"] =
        0.5 * (registration_errors[(n - 1) / 2] + registration_errors[n / 2]);
    out["registration_error_max"] = registration_errors.back();
  }
  return out;
}

Json Cameras(const Map& map) {
  Json cameras = Json::array();
  for (const MapCamera& entry : map.cameras) {
    const Camera& camera = entry.camera;
    cameras.push_back({{"camera_id", entry.camera_id},
                       {"width", camera.width},
                       {"height", camera.height},
                       {"fx", camera.fx},
                       {"fy", camera.fy},
                       {"cx", camera.cx},
                       {"cy", camera.cy},
                       {"distortion", camera.distortion},
                       {"source", IntrinsicsSourceName(camera.source)}});
  }
  return cameras;
}

}  // namespace

std::string MapSummaryJson(const Map& map) {
  Json summary;
  if (map.origin) {
    summary["frame"] = "ENU metres about origin";
    summary["origin"] = {
        {"lat", map.origin->lat_deg}, {"lon", map.origin->lon_deg}, {"alt", map.origin->alt_m}};
  } else {
    summary["frame"] = "reconstruction frame (not geo-registered)";
    summary["origin"] = nullptr;
  }
  summary["cameras"] = Cameras(map);
  summary["key_frames"] = KeyFrames(map);
  summary["landmarks"] = {{"count", map.landmarks.size()}, {"extent", Extent(map)}};
  summary["observations"] = Observations(map);
  Json inputs = Json::array();
  for (const InputRecord& input : map.build.inputs) {
    inputs.push_back(
        {{"name", input.name}, {"size_bytes", input.size_bytes}, {"crc32", input.crc32}});
  }
  summary["build"] = {{"project_version", map.build.project_version},
                      {"parameters", map.build.parameters},
                      {"inputs", inputs}};
  return summary.dump(2, ' ', false, Json::error_handler_t::replace);
}

}  // namespace bimodal
