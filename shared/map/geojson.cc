#include "shared/map/geojson.h"

#include <algorithm>
#include <vector>

#include <nlohmann/json.hpp>

#include "shared/geodesy/geodesy.h"
#include "shared/geometry/rigid3.h"
#include "shared/util/error.h"
#include "shared/util/file.h"

namespace bimodal {
namespace {

// ordered_json keeps "type", "geometry", "properties" in the order people
// expect to read them.
using Json = nlohmann::ordered_json;

Json Position(const Geodetic& point) { return Json::array({point.lon_deg, point.lat_deg}); }

Json Feature(Json geometry, Json properties) {
  return Json{{"type", "Feature"},
              {"geometry", std::move(geometry)},
              {"properties", std::move(properties)}};
}

Json KeyFramePoint(const KeyFrame& key_frame, const Geodetic& centre) {
  Json properties{{"kind", "key_frame"},
                  {"frame_id", key_frame.frame_id},
                  {"name", key_frame.name},
                  {"alt_m", centre.alt_m}};
  if (key_frame.geotag) {
    const Geotag& geotag = *key_frame.geotag;
    properties["geotag_lat"] = geotag.position.lat_deg;
    properties["geotag_lon"] = geotag.position.lon_deg;
    properties["geotag_alt_m"] = geotag.position.alt_m;
    properties["geotag_accuracy_m"] = geotag.accuracy_m;
    properties["geotag_interpolated"] = geotag.interpolated;
  }
  if (key_frame.registration_error) {
    properties["registration_error_m"] = *key_frame.registration_error;
  }
  return Feature(Json{{"type", "Point"}, {"coordinates", Position(centre)}}, std::move(properties));
}

}  // namespace

std::string KeyFrameTracksGeoJson(const Map& map) {
  if (!map.origin) {
    throw InputError("map", 0, "origin",
                     "the map is not geo-registered, so its key frames have no WGS84 position");
  }
  const EnuFrame enu(*map.origin);
  std::vector<const KeyFrame*> key_frames;
  for (const KeyFrame& key_frame : map.key_frames) key_frames.push_back(&key_frame);
  std::stable_sort(key_frames.begin(), key_frames.end(),
                   [](const KeyFrame* a, const KeyFrame* b) { return a->frame_id < b->frame_id; });

  Json track = Json::array();
  Json points = Json::array();
  for (const KeyFrame* key_frame : key_frames) {
    const Eigen::Vector3d centre_in_enu = CameraCenterInWorld(key_frame->cam_from_map);
    if (!centre_in_enu.allFinite()) {
      throw InputError("map", 0,
                       "key frame " + std::to_string(key_frame->frame_id) + " cam_from_map",
                       "camera centre is not finite");
    }
    const Geodetic centre = enu.ToGeodetic(centre_in_enu);
    track.push_back(Position(centre));
    points.push_back(KeyFramePoint(*key_frame, centre));
  }

  Json features = Json::array();
  if (track.size() >= 2) {
    features.push_back(
        Feature(Json{{"type", "LineString"}, {"coordinates", std::move(track)}},
                Json{{"kind", "key_frame_track"}, {"num_key_frames", key_frames.size()}}));
  }
  for (Json& point : points) features.push_back(std::move(point));
  return Json{{"type", "FeatureCollection"}, {"features", std::move(features)}}.dump(
             1, ' ', false, Json::error_handler_t::replace) +
         "\n";
}

void WriteKeyFrameTracksGeoJson(const std::string& path, const Map& map) {
  WriteFileAtomically(path, KeyFrameTracksGeoJson(map));
}

}  // namespace bimodal
