#include "shared/map/geojson.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/geodesy/geodesy.h"
#include "shared/geometry/rigid3.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "tests/helpers/random.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

using ::bimodal::testing::TempDir;
using Json = nlohmann::json;

constexpr double kDegreeTolerance = 1e-9;

// Key frames stored out of frame_id order (30, 10, 20, 40), 100 m apart
// along a street; frame 10 carries a geotag and a registration error.
Map MakeGeoMap() {
  Random random = testing::TestRandom();
  Map map;
  map.origin = Geodetic{47.3769, 8.5417, 408.0};
  for (const uint32_t frame_id : {30u, 10u, 20u, 40u}) {
    KeyFrame key_frame;
    key_frame.frame_id = frame_id;
    key_frame.name = "frame-" + std::to_string(frame_id) + ".jpg";
    const Eigen::Quaterniond rotation(
        Eigen::AngleAxisd(random.Uniform(-3, 3), Eigen::Vector3d::UnitY()));
    const Eigen::Vector3d centre(10.0 * frame_id, random.Uniform(-5, 5), 1.6);
    key_frame.cam_from_map = Rigid3d(rotation, -(rotation * centre));
    if (frame_id == 10) {
      key_frame.geotag = Geotag{Geodetic{47.3770, 8.5430, 409.0}, 4.5, true};
      key_frame.registration_error = 2.25;
    }
    map.key_frames.push_back(key_frame);
  }
  return map;
}

std::vector<const KeyFrame*> SortedByFrameId(const Map& map) {
  std::vector<const KeyFrame*> sorted;
  for (const KeyFrame& key_frame : map.key_frames) sorted.push_back(&key_frame);
  std::sort(sorted.begin(), sorted.end(),
            [](const KeyFrame* a, const KeyFrame* b) { return a->frame_id < b->frame_id; });
  return sorted;
}

void ExpectPositionOf(const KeyFrame& key_frame, const EnuFrame& enu, const Json& position) {
  const Geodetic expected = enu.ToGeodetic(CameraCenterInWorld(key_frame.cam_from_map));
  ASSERT_EQ(position.size(), 2u);
  EXPECT_NEAR(position[0].get<double>(), expected.lon_deg, kDegreeTolerance);
  EXPECT_NEAR(position[1].get<double>(), expected.lat_deg, kDegreeTolerance);
}

TEST(GeoJsonTest, TrackAndPointsInFrameIdOrder) {
  const Map map = MakeGeoMap();
  const EnuFrame enu(*map.origin);
  const Json json = Json::parse(KeyFrameTracksGeoJson(map));
  EXPECT_EQ(json["type"], "FeatureCollection");
  const Json& features = json["features"];
  ASSERT_EQ(features.size(), 1 + map.key_frames.size());

  const Json& track = features[0];
  EXPECT_EQ(track["type"], "Feature");
  EXPECT_EQ(track["geometry"]["type"], "LineString");
  EXPECT_EQ(track["properties"]["kind"], "key_frame_track");
  const std::vector<const KeyFrame*> sorted = SortedByFrameId(map);
  const Json& coordinates = track["geometry"]["coordinates"];
  ASSERT_EQ(coordinates.size(), sorted.size());
  for (size_t i = 0; i < sorted.size(); ++i) {
    SCOPED_TRACE("position " + std::to_string(i));
    ExpectPositionOf(*sorted[i], enu, coordinates[i]);
  }

  for (size_t i = 0; i < sorted.size(); ++i) {
    const Json& point = features[1 + i];
    EXPECT_EQ(point["geometry"]["type"], "Point");
    ExpectPositionOf(*sorted[i], enu, point["geometry"]["coordinates"]);
    const Json& properties = point["properties"];
    EXPECT_EQ(properties["kind"], "key_frame");
    EXPECT_EQ(properties["frame_id"], sorted[i]->frame_id);
    EXPECT_EQ(properties["name"], sorted[i]->name);
    EXPECT_NEAR(properties["alt_m"].get<double>(),
                enu.ToGeodetic(CameraCenterInWorld(sorted[i]->cam_from_map)).alt_m, 1e-6);
    EXPECT_EQ(properties.contains("geotag_lat"), sorted[i]->geotag.has_value());
    EXPECT_EQ(properties.contains("registration_error_m"),
              sorted[i]->registration_error.has_value());
  }
  const Json& tagged = features[1]["properties"];  // frame 10
  EXPECT_EQ(tagged["geotag_lat"], 47.3770);
  EXPECT_EQ(tagged["geotag_lon"], 8.5430);
  EXPECT_EQ(tagged["geotag_alt_m"], 409.0);
  EXPECT_EQ(tagged["geotag_accuracy_m"], 4.5);
  EXPECT_EQ(tagged["geotag_interpolated"], true);
  EXPECT_EQ(tagged["registration_error_m"], 2.25);
}

TEST(GeoJsonTest, RefusesAMapWithoutOrigin) {
  Map map = MakeGeoMap();
  map.origin.reset();
  try {
    KeyFrameTracksGeoJson(map);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "origin");
  }
  const TempDir dir;
  EXPECT_THROW(WriteKeyFrameTracksGeoJson(dir.File("track.geojson"), map), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.File("track.geojson")));
}

TEST(GeoJsonTest, NoLineStringBelowTwoKeyFrames) {
  Map map = MakeGeoMap();
  map.key_frames.resize(1);
  const Json one = Json::parse(KeyFrameTracksGeoJson(map));
  ASSERT_EQ(one["features"].size(), 1u);
  EXPECT_EQ(one["features"][0]["geometry"]["type"], "Point");
  map.key_frames.clear();
  EXPECT_TRUE(Json::parse(KeyFrameTracksGeoJson(map))["features"].empty());
}

TEST(GeoJsonTest, WritesTheFile) {
  const Map map = MakeGeoMap();
  const TempDir dir;
  WriteKeyFrameTracksGeoJson(dir.File("track.geojson"), map);
  EXPECT_EQ(ReadFileToString(dir.File("track.geojson")), KeyFrameTracksGeoJson(map));
  EXPECT_THROW(WriteKeyFrameTracksGeoJson(dir.File("missing/track.geojson"), map), IoError);
}

}  // namespace
}  // namespace bimodal
