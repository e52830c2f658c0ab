// `mapper build` on the real image sets of ../shared/data/vision, against
// their ground truth (issue 6): fountain-P11 with known and with unknown
// intrinsics, templering with known intrinsics, and the Lund walk with EXIF
// intrinsics and phone GPS. Image collections, so every image is a key
// frame (--every-frame); errors after `mapper align` to the truth (AlignMap).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/align.h"
#include "mapper/build.h"
#include "shared/geodesy/geodesy.h"
#include "shared/map/colmap_io.h"
#include "tests/helpers/test_data.h"

namespace bimodal {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2),
                   values.end());
  return values[values.size() / 2];
}

BuildResult BuildCollection(const std::string& images, const std::string& intrinsics) {
  BuildOptions options;
  options.front_end.input = testing::DataPath(images);
  if (!intrinsics.empty()) options.front_end.intrinsics_path = testing::DataPath(intrinsics);
  options.front_end.key_frames.every_frame = true;
  return RunBuild(options);
}

struct Errors {
  int frames = 0;
  double center_median = 0.0;  // reference units
  double rotation_median_deg = 0.0;
};

Errors AlignedErrors(const std::string& gt, Map map, double max_error) {
  AlignOptions options;
  options.max_error = max_error;
  const AlignResult aligned =
      AlignMap(ReadColmapText(testing::DataPath(gt)), testing::DataPath(gt), options, &map);
  return {aligned.common_images, Median(aligned.residuals), Median(aligned.rotation_errors_deg)};
}

TEST(BuildRealDataTest, FountainWithKnownIntrinsics) {
  BIMODAL_REQUIRE_DATA("vision/fountain-P11/images");
  const BuildResult result =
      BuildCollection("vision/fountain-P11/images", "vision/fountain-P11/gt/camera.yml");
  ASSERT_EQ(result.map.key_frames.size(), 11u);
  // The ground truth is in metres; 5 cm keeps any frame off by more than
  // ten times the target out of the similarity.
  const Errors errors = AlignedErrors("vision/fountain-P11/gt", result.map, 0.05);
  std::cout << "[ measured ] fountain-P11, known intrinsics: " << errors.frames
            << " frames, centre error median " << errors.center_median * 1000.0
            << " mm, rotation error median " << errors.rotation_median_deg << " deg\n";
  EXPECT_LE(errors.center_median, 0.003);       // the target, 3 mm
  EXPECT_LE(errors.rotation_median_deg, 0.05);  // and 0.05 degrees
}

TEST(BuildRealDataTest, FountainWithUnknownIntrinsics) {
  BIMODAL_REQUIRE_DATA("vision/fountain-P11/images");
  const BuildResult result = BuildCollection("vision/fountain-P11/images", "");
  ASSERT_EQ(result.map.key_frames.size(), 11u);
  const Camera& camera = result.map.cameras.front().camera;
  const Errors errors = AlignedErrors("vision/fountain-P11/gt", result.map, 0.05);
  std::cout << "[ measured ] fountain-P11, unknown intrinsics: focal " << camera.fx
            << " px (truth 2759.5), centre error median " << errors.center_median * 1000.0
            << " mm, rotation error median " << errors.rotation_median_deg << " deg\n";
  // COLMAP 3.8 measured 6 mm and 0.5 degrees here; the focal length from a
  // 60-degree start to within 0.5% of the calibration.
  EXPECT_NEAR(camera.fx, 2759.5, 0.005 * 2759.5);
  EXPECT_LE(errors.center_median, 0.006);
  EXPECT_LE(errors.rotation_median_deg, 1.0);
}

TEST(BuildRealDataTest, TempleringLargestComponent) {
  BIMODAL_REQUIRE_DATA("vision/templering/images");
  const BuildResult result =
      BuildCollection("vision/templering/images", "vision/templering/gt/camera.yml");
  std::cout << "[ measured ] templering: " << result.map.key_frames.size()
            << " of 47 frames in the largest component; " << result.components.size()
            << " component(s)\n";
  // The issue asks for 35 (COLMAP registers 33). The file order is not the
  // ring's: 31 to 32 jumps 164 degrees round it, and frames 32-39 and 42-47
  // are turned 120 to 180 degrees in the image against their nearest views
  // in the other frames (the gantry's other configuration: 42 sees what 13
  // sees, 3 degrees apart, turned 177 degrees). Loop candidates by signature
  // up to rotation find those neighbours; by the upright layout they were
  // missed and the two sets never linked (33 of 47).
  EXPECT_GE(result.map.key_frames.size(), 35u);
  // The ring is about 0.1 m across (its README's bounding box); 5 mm.
  const Errors errors = AlignedErrors("vision/templering/gt", result.map, 0.005);
  std::cout << "[ measured ] templering: centre error median " << errors.center_median * 1000.0
            << " mm, rotation error median " << errors.rotation_median_deg << " deg\n";
  EXPECT_LE(errors.rotation_median_deg, 1.0);
}

TEST(BuildRealDataTest, LundWalkWithPhoneGps) {
  BIMODAL_REQUIRE_DATA("vision/lund/images");
  BuildOptions options;
  options.front_end.input = testing::DataPath("vision/lund/images");
  options.front_end.key_frames.every_frame = true;
  const BuildResult result = RunBuild(options);
  const Map& map = result.map;
  ASSERT_TRUE(map.origin.has_value());
  int posed = 0;
  for (const FramePose& pose : result.frames) posed += pose.registered ? 1 : 0;
  // Horizontal distance between the map's camera centres and their EXIF GPS
  // positions, frames 1-26 (27-29 repeat a stale fix); and the cameras'
  // roll against the map's horizontal (the image x axis of a phone held
  // upright is level).
  const EnuFrame enu(*map.origin);
  std::vector<double> horizontal, roll_deg;
  for (const KeyFrame& frame : map.key_frames) {
    const Eigen::Matrix3d world_from_cam = frame.cam_from_map.rotation.inverse().toRotationMatrix();
    roll_deg.push_back(std::asin(std::abs(world_from_cam.col(0).z())) * 180.0 / M_PI);
    if (!frame.geotag || frame.name >= "27.jpg") continue;
    const Eigen::Vector3d gps = enu.ToEnu(frame.geotag->position);
    horizontal.push_back((CameraCenterInWorld(frame.cam_from_map) - gps).head<2>().norm());
  }
  std::cout << "[ measured ] lund: " << posed << " of 29 frames posed, " << map.key_frames.size()
            << " in the map; horizontal distance to GPS (frames 1-26) median " << Median(horizontal)
            << " m; camera roll median " << Median(roll_deg) << " deg\n";
  EXPECT_GE(posed, 27);
  EXPECT_LE(Median(horizontal), 5.0);
  EXPECT_LE(Median(roll_deg), 5.0);
}

}  // namespace
}  // namespace bimodal
