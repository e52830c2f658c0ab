// The localizer's vision half on real images with ground truth (issue 7):
// maps built by the mapper from all but the held-out images, aligned to the
// ground truth (`mapper align`), then the held-out images placed as shots.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "localizer/shot.h"
#include "localizer/vision.h"
#include "mapper/align.h"
#include "mapper/build.h"
#include "shared/map/colmap_io.h"
#include "tests/helpers/temp_dir.h"
#include "tests/helpers/test_data.h"

namespace bimodal {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

// A folder of links to the images of `folder` but those in `held_out`.
std::string ImagesWithout(const testing::TempDir& dir, const std::string& folder,
                          const std::vector<std::string>& held_out) {
  std::string images = dir.File("images");
  std::filesystem::create_directory(images);
  for (const auto& entry : std::filesystem::directory_iterator(testing::DataPath(folder))) {
    const std::string name = entry.path().filename().string();
    if (std::find(held_out.begin(), held_out.end(), name) != held_out.end()) continue;
    std::filesystem::create_symlink(entry.path(), images + "/" + name);
  }
  return images;
}

// The map of the images in `images`, aligned to the ground truth `gt`.
Map AlignedMap(const std::string& images, const std::string& gt, double max_error) {
  BuildOptions options;
  options.front_end.input = images;
  options.front_end.intrinsics_path = testing::DataPath(gt + "/camera.yml");
  options.front_end.key_frames.every_frame = true;
  options.register_frames = false;
  Map map = RunBuild(options).map;
  AlignOptions align;
  align.max_error = max_error;
  AlignMap(ReadColmapText(testing::DataPath(gt)), testing::DataPath(gt), align, &map);
  return map;
}

struct ShotError {
  bool accepted = false;
  double position = 0.0;      // reference units
  double rotation_deg = 0.0;  // angle of R_est R_true^T
  std::string reason;
};

ShotError ErrorOf(const VisionResult& result, const Map& truth, const std::string& name) {
  ShotError error;
  error.accepted = result.accepted;
  error.reason = result.reason;
  const auto frame = std::find_if(truth.key_frames.begin(), truth.key_frames.end(),
                                  [&](const KeyFrame& k) { return k.name == name; });
  EXPECT_NE(frame, truth.key_frames.end()) << name;
  if (frame == truth.key_frames.end() || result.places.empty() ||
      !result.places.front().pose.success) {
    return error;
  }
  error.position = (result.position_in_map - CameraCenterInWorld(frame->cam_from_map)).norm();
  error.rotation_deg =
      Eigen::AngleAxisd(result.cam_from_map.rotation * frame->cam_from_map.rotation.inverse())
          .angle() *
      kRadToDeg;
  return error;
}

TEST(VisionRealDataTest, FountainHeldOutShots) {
  BIMODAL_REQUIRE_DATA("vision/fountain-P11/images");
  const testing::TempDir dir;
  const std::vector<std::string> shots = {"0003.jpg", "0007.jpg"};
  const std::string images = ImagesWithout(dir, "vision/fountain-P11/images", shots);
  const Map map = AlignedMap(images, "vision/fountain-P11/gt", 0.05);
  ASSERT_EQ(map.key_frames.size(), 9u);
  const Map truth = ReadColmapText(testing::DataPath("vision/fountain-P11/gt"));
  const std::string intrinsics = testing::DataPath("vision/fountain-P11/gt/camera.yml");

  VisionOptions full;
  full.max_image_size = 0;
  const VisionOptions standard;  // the default shot size
  for (const auto& [label, options] : std::vector<std::pair<std::string, VisionOptions>>{
           {"full resolution", full}, {"default size", standard}}) {
    const VisionLocalizer localizer(map, options);
    for (const std::string& name : shots) {
      const Shot shot =
          LoadShot(testing::DataPath("vision/fountain-P11/images/" + name), intrinsics, map);
      const VisionResult result = localizer.Localize(shot);
      const ShotError error = ErrorOf(result, truth, name);
      std::cout << "[ measured ] fountain " << name << " at " << label << ": "
                << (error.accepted ? "accepted" : "rejected") << " (" << error.reason
                << "), position error " << error.position * 1000.0 << " mm, rotation error "
                << error.rotation_deg << " deg, features " << result.timings.features
                << " s, total " << result.timings.total << " s\n";
      ASSERT_TRUE(error.accepted) << name << " at " << label << ": " << error.reason;
      if (label == "full resolution") {
        // The targets (COLMAP's image_registrator: 3.4 and 2.3 mm, 0.03 degrees).
        EXPECT_LE(error.position, 0.005) << name;
        EXPECT_LE(error.rotation_deg, 0.05) << name;
      } else {
        EXPECT_LE(error.position, 0.010) << name;
      }
    }
  }

  // A shot of another scene: the graffiti wall against the fountain map.
  const VisionLocalizer localizer(map, standard);
  const Shot graf = LoadShot(testing::DataPath("vision/graf/img1.png"), "", map);
  const VisionResult result = localizer.Localize(graf);
  std::cout << "[ measured ] graf img1 against the fountain map: "
            << (result.accepted ? "accepted" : "rejected") << " (" << result.reason << ")\n";
  EXPECT_FALSE(result.accepted);
}

TEST(VisionRealDataTest, TempleringEveryFifthFrameHeldOut) {
  BIMODAL_REQUIRE_DATA("vision/templering/images");
  const testing::TempDir dir;
  std::vector<std::string> held_out;
  for (int i = 5; i <= 47; i += 5) {
    char name[32];
    std::snprintf(name, sizeof(name), "templeR%04d.png", i);
    held_out.emplace_back(name);
  }
  const std::string images = ImagesWithout(dir, "vision/templering/images", held_out);
  // The ring is about 0.1 m across; 5 mm keeps gross errors out of the similarity.
  const Map map = AlignedMap(images, "vision/templering/gt", 0.005);
  const Map truth = ReadColmapText(testing::DataPath("vision/templering/gt"));
  const std::string intrinsics = testing::DataPath("vision/templering/gt/camera.yml");
  const VisionLocalizer localizer(map, VisionOptions());
  std::vector<double> rotation_deg;
  int rejected = 0;
  for (const std::string& name : held_out) {
    const Shot shot =
        LoadShot(testing::DataPath("vision/templering/images/" + name), intrinsics, map);
    const ShotError error = ErrorOf(localizer.Localize(shot), truth, name);
    std::cout << "[ measured ] templering " << name << ": "
              << (error.accepted ? "accepted" : "rejected") << " (" << error.reason
              << "), position error " << error.position * 1000.0 << " mm, rotation error "
              << error.rotation_deg << " deg\n";
    if (error.accepted) {
      rotation_deg.push_back(error.rotation_deg);
    } else {
      ++rejected;
    }
  }
  ASSERT_FALSE(rotation_deg.empty());
  std::nth_element(rotation_deg.begin(),
                   rotation_deg.begin() + static_cast<long>(rotation_deg.size() / 2),
                   rotation_deg.end());
  const double median = rotation_deg[rotation_deg.size() / 2];
  std::cout << "[ measured ] templering: " << rotation_deg.size() << " of " << held_out.size()
            << " held-out frames placed (" << rejected << " rejected), rotation error median "
            << median << " deg\n";
  EXPECT_LE(median, 1.0);
  // The map holds all 38 frames in one component (issue 6), so every
  // held-out frame lies between two of its neighbours round the ring
  // (measured: 296 to 709 inliers each).
  EXPECT_EQ(rejected, 0);
}

}  // namespace
}  // namespace bimodal
