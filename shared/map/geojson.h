// GeoJSON (RFC 7946) of a map's key-frame track, for any web map (Leaflet,
// QGIS, geojson.io).
//
// Positions are [lon, lat] in WGS84 degrees (RFC 7946 order), converted from
// the map frame (ENU about map.origin) by EnuFrame; numbers are written in
// their shortest round-trip form, far finer than the 1e-8 deg (1 mm) needed.
// The layout is a FeatureCollection of
// - one LineString through the key-frame camera centres in frame_id order,
//   properties {"kind": "key_frame_track", "num_key_frames": N}; left out when
//   the map has fewer than 2 key frames (RFC 7946 requires two positions);
// - one Point per key frame, in frame_id order, at its camera centre, with
//   properties kind ("key_frame"), frame_id, name, alt_m (ellipsoidal height of
//   the centre), and when the frame has a geotag geotag_lat, geotag_lon,
//   geotag_alt_m, geotag_accuracy_m (0 = unknown) and geotag_interpolated, and
//   registration_error_m when the frame has one (KeyFrame::registration_error).
//   Flat properties show directly in web maps' popups and QGIS's table.
#pragma once

#include <string>

#include "shared/map/map.h"

namespace bimodal {

// Throws InputError("map", 0, "origin", ...) for a map that is not
// geo-registered (its frame has no place on Earth), and InputError("map", 0,
// "key frame <id> cam_from_map", ...) for a non-finite pose.
std::string KeyFrameTracksGeoJson(const Map& map);

// KeyFrameTracksGeoJson written atomically to `path` (IoError when it cannot).
void WriteKeyFrameTracksGeoJson(const std::string& path, const Map& map);

}  // namespace bimodal
