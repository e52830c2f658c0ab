#include "shared/map/map_summary.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/helpers/synthetic_scene.h"
#include "tools/sim/sample_model.h"

namespace bimodal {
namespace {

TEST(MapSummaryTest, CountsAndExtentMatchTheMap) {
  SyntheticSceneOptions options;
  options.num_cameras = 4;
  options.num_points = 50;
  Map map = SampleMap(MakeSyntheticScene(options), Geodetic{10.0, 20.0, 0.0});
  map.key_frames[0].registration_error = 0.5;
  map.key_frames[1].registration_error = 2.0;
  map.key_frames[3].registration_error = 1.0;
  const auto summary = nlohmann::json::parse(MapSummaryJson(map));
  EXPECT_EQ(summary["origin"]["lat"], 10.0);
  EXPECT_EQ(summary["key_frames"]["count"], 4);
  EXPECT_EQ(summary["landmarks"]["count"], 50);
  size_t observations = 0;
  double min_x = 1e9;
  for (const Landmark& landmark : map.landmarks) {
    observations += landmark.observations.size();
    min_x = std::min(min_x, landmark.position_in_map.x());
  }
  EXPECT_EQ(summary["observations"]["total"], observations);
  EXPECT_DOUBLE_EQ(summary["landmarks"]["extent"]["min"][0].get<double>(), min_x);
  // Cameras 1 m apart along the street, with centimetre jitter.
  EXPECT_NEAR(summary["key_frames"]["path_length"].get<double>(), 3.0, 0.3);
  EXPECT_EQ(summary["cameras"][0]["width"], 640);
  EXPECT_EQ(summary["key_frames"]["with_registration_error"], 3);
  EXPECT_EQ(summary["key_frames"]["registration_error_median"], 1.0);
  EXPECT_EQ(summary["key_frames"]["registration_error_max"], 2.0);
}

TEST(MapSummaryTest, MapWithoutOriginSaysSo) {
  const auto summary = nlohmann::json::parse(MapSummaryJson(Map()));
  EXPECT_TRUE(summary["origin"].is_null());
  EXPECT_TRUE(summary["landmarks"]["extent"].is_null());
}

}  // namespace
}  // namespace bimodal
