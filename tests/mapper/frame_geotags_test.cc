#include "mapper/frame_geotags.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shared/tables/csv.h"
#include "tests/helpers/expect_input_error.h"

namespace bimodal {
namespace {

GeotagTable Table(const std::string& text) { return ParseGeotags(ParseCsv(text, "tags.csv")); }

std::vector<FrameStamp> Frames(int count, bool video, double fps = 10.0) {
  std::vector<FrameStamp> frames;
  for (int i = 0; i < count; ++i) {
    frames.push_back({i, "img" + std::to_string(i) + ".jpg", video ? i / fps : i, video});
  }
  return frames;
}

TEST(FrameGeotagsTest, FrameKeysInterpolateBetweenTags) {
  const GeotagTable table = Table(
      "frame,lat,lon,alt,accuracy_m\n"
      "2,43.0,-80.0,300,3\n"
      "6,43.0004,-80.0008,304,5\n");
  const std::vector<std::optional<Geotag>> tags = GeotagFrames(table, Frames(8, false));
  ASSERT_EQ(tags.size(), 8u);
  EXPECT_FALSE(tags[0].has_value());  // before the first tag
  EXPECT_FALSE(tags[7].has_value());  // after the last
  ASSERT_TRUE(tags[2] && tags[6] && tags[3]);
  EXPECT_FALSE(tags[2]->interpolated);
  EXPECT_DOUBLE_EQ(tags[2]->accuracy_m, 3.0);
  EXPECT_TRUE(tags[3]->interpolated);  // a quarter of the way
  EXPECT_NEAR(tags[3]->position.lat_deg, 43.0001, 1e-12);
  EXPECT_NEAR(tags[3]->position.lon_deg, -80.0002, 1e-12);
  EXPECT_NEAR(tags[3]->position.alt_m, 301.0, 1e-9);
  EXPECT_NEAR(tags[3]->accuracy_m, 3.5, 1e-12);
}

TEST(FrameGeotagsTest, ImageAndTimeKeys) {
  const std::vector<std::optional<Geotag>> by_name =
      GeotagFrames(Table("image,lat,lon\nimg1.jpg,43,-80\nimg3.jpg,43.002,-80\nother.jpg,1,1\n"),
                   Frames(4, false));
  ASSERT_TRUE(by_name[1] && by_name[2] && by_name[3]);
  EXPECT_NEAR(by_name[2]->position.lat_deg, 43.001, 1e-12);
  EXPECT_EQ(by_name[1]->accuracy_m, 0.0);  // unknown
  // Video time: frames at 10 Hz, tags at 0 s and 1 s.
  const std::vector<std::optional<Geotag>> by_time =
      GeotagFrames(Table("time_s,lat,lon\n0,43,-80\n1.0,43.001,-80\n"), Frames(12, true));
  ASSERT_TRUE(by_time[4].has_value());
  EXPECT_NEAR(by_time[4]->position.lat_deg, 43.0004, 1e-12);
  EXPECT_FALSE(by_time[11].has_value());
  // A fix just after the video's end still brackets its last frames.
  const std::vector<std::optional<Geotag>> bracketed =
      GeotagFrames(Table("time_s,lat,lon\n0,43,-80\n1.5,43.0015,-80\n"), Frames(12, true));
  ASSERT_TRUE(bracketed[11].has_value());
  EXPECT_NEAR(bracketed[11]->position.lat_deg, 43.0011, 1e-12);
}

TEST(FrameGeotagsTest, RefusesTagsThatMatchNoFrame) {
  testing::ExpectInputError(
      [] { GeotagFrames(Table("frame,lat,lon\n50,43,-80\n"), Frames(10, false)); }, "tags.csv", 1,
      "frame", "none of its 1 geotags matches a frame");
  testing::ExpectInputError(
      [] { GeotagFrames(Table("time_s,lat,lon\n0,43,-80\n"), Frames(10, false)); }, "tags.csv", 1,
      "time_s", "need a video");
}

}  // namespace
}  // namespace bimodal
