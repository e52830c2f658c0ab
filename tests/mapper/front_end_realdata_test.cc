// The front end on the first 10 images of the Lund walk (OpenSfM's sample,
// iPhone 4S; linked into a temporary folder, the data stays in place):
// without an intrinsics file or a geotags CSV, the camera comes from EXIF
// (35 mm equivalent 35 mm: f = 35 / 36 x 1024 = 995.6 px) and every image's
// EXIF GPS becomes its geotag.
#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "mapper/front_end.h"
#include "tests/helpers/temp_dir.h"
#include "tests/helpers/test_data.h"

namespace bimodal {
namespace {

TEST(FrontEndRealDataTest, LundCameraAndGeotagsFromExif) {
  BIMODAL_REQUIRE_DATA("vision/lund/images");
  testing::TempDir temp;
  for (int i = 1; i <= 10; ++i) {
    const std::string name = (i < 10 ? "0" : "") + std::to_string(i) + ".jpg";
    std::filesystem::create_symlink(testing::DataPath("vision/lund/images/" + name),
                                    temp.File(name));
  }
  FrontEndOptions options;
  options.input = temp.path();
  options.key_frames.min_shared_last = 100;
  options.key_frames.min_shared_before = 30;
  const FrontEndResult result = RunFrontEnd(options);
  ASSERT_EQ(result.frame_names.size(), 10u);
  EXPECT_EQ(result.camera.source, IntrinsicsSource::kExif);
  EXPECT_TRUE(result.calibrated);
  EXPECT_NEAR(result.camera.fx, 35.0 / 36.0 * 1024.0, 0.5);
  EXPECT_EQ(result.geotag_source, "exif");
  for (const auto& tag : result.geotags) {
    ASSERT_TRUE(tag.has_value());
    EXPECT_NEAR(tag->position.lat_deg, 55.7, 0.1);  // Lund
    EXPECT_NEAR(tag->position.lon_deg, 13.2, 0.1);
  }
  int linked = 0;
  for (const KeyFramePair& pair : result.pairs) linked += pair.reason.empty() ? 1 : 0;
  int segments = 0;
  for (const KeyFrameChoice& key : result.key_frames) segments += key.new_segment ? 1 : 0;
  EXPECT_EQ(segments, 0);  // a continuous walk
  std::cout << "[ measured ] lund: " << result.key_frames.size() << " key frames of 10, "
            << result.pairs.size() << " pairs (" << linked << " linked), features "
            << result.seconds_features << " s, key frames " << result.seconds_key_frames << " s\n";
}

}  // namespace
}  // namespace bimodal
