// `localizer vision` end to end on the simulator's `sample` scene, through
// the commands a user runs: simulate -> mapper build (every frame a key
// frame: a localization map wants every view it can get) -> mapper align to
// the true frame poses -> localizer vision on the query shots, against the
// shots' true poses (issue 7). Label `pipeline`: minutes, release only.
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/map/colmap_io.h"
#include "shared/tables/csv.h"
#include "tests/helpers/run_command.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

TEST(VisionSampleTest, ShotsOfTheSampleScene) {
  const testing::TempDir dir;
  const std::string sample = dir.File("sample");
  const auto run = [](const std::string& command, const std::string& arguments) {
    const testing::CommandResult result = testing::RunProjectCommand(command, arguments + " -q");
    EXPECT_EQ(result.exit_code, 0) << command << " " << arguments << "\n" << result.err;
    return result;
  };
  run("simulate", sample + " --preset sample --seed 1");
  run("mapper", "build " + sample + "/frames --intrinsics " + sample + "/camera.yml --geotags " +
                    sample + "/geotags.csv --every-frame --no-frames -o " + dir.File("map"));
  run("mapper", "align " + dir.File("map") + " --reference " + sample +
                    "/truth/frames --origin 43.4723,-80.5449,330 --max-error 2 -o " +
                    dir.File("aligned"));
  run("localizer", "vision --map " + dir.File("aligned") + " --shots " + sample + "/shots.csv -o " +
                       dir.File("results.jsonl"));
  if (HasFailure()) return;

  const Map truth = ReadColmapText(sample + "/truth/shots");
  std::map<std::string, Eigen::Vector3d> true_center;
  for (const KeyFrame& frame : truth.key_frames) {
    true_center[frame.name] = CameraCenterInWorld(frame.cam_from_map);
  }
  const CsvTable occlusion = ReadCsvFile(sample + "/truth/occlusion.csv");
  std::map<std::string, double> occluded;
  for (size_t row = 0; row < occlusion.num_rows(); ++row) {
    occluded[occlusion.GetString(row, "image")] = occlusion.GetDouble(row, "occluded_fraction");
  }

  int clear = 0, clear_within = 0, heavy = 0, heavy_right = 0, heavy_rejected = 0;
  int accepted = 0, covered = 0, confidently_wrong = 0;
  std::ifstream results(dir.File("results.jsonl"));
  std::string line;
  while (std::getline(results, line)) {
    const nlohmann::json r = nlohmann::json::parse(line);
    const std::string image = r.at("image");
    ASSERT_TRUE(true_center.count(image)) << image;
    const bool placed = r.at("vision").at("status") == "accepted";
    double error = INFINITY, accuracy = 0.0;
    if (placed) {
      const auto& p = r.at("pose").at("position_in_map");
      error = (Eigen::Vector3d(p[0], p[1], p[2]) - true_center[image]).norm();
      accuracy = r.at("accuracy");
      ++accepted;
      covered += error <= accuracy ? 1 : 0;
      // Wrong by more than 5 m with a radius that does not say so.
      if (error > 5.0 && accuracy < error) ++confidently_wrong;
    }
    std::cout << "[ measured ] " << image << " occluded " << occluded[image] << ": "
              << r.at("vision").at("status") << ", error " << error << " m ("
              << r.at("vision").at("reason") << ")\n";
    if (occluded[image] == 0.0) {
      ++clear;
      clear_within += error <= 0.5 ? 1 : 0;
    } else if (occluded[image] > 0.5) {
      ++heavy;
      heavy_right += placed && (error <= 0.5 || error <= accuracy) ? 1 : 0;
      heavy_rejected += placed ? 0 : 1;
    }
  }
  std::cout << "[ measured ] sample: " << clear_within << " of " << clear
            << " unoccluded shots within 0.5 m; " << heavy << " more than half occluded ("
            << heavy_right << " right, " << heavy_rejected << " rejected); " << accepted
            << " accepted, " << covered << " within their accuracy radius; " << confidently_wrong
            << " confidently wrong by more than 5 m\n";
  ASSERT_GT(clear, 0);
  EXPECT_GE(clear_within, 0.9 * clear);  // the 90%
  // The issue: heavily occluded shots right or rejected (the sample's
  // occluders cover at most about 0.46 of a shot, so there may be none), and
  // no shot ever more than 5 m wrong with a radius that hides it. Coverage
  // of the radius is reported, not held: it does not model the landmarks'
  // own errors (vision.h).
  EXPECT_EQ(heavy_right + heavy_rejected, heavy);
  EXPECT_EQ(confidently_wrong, 0);
}

}  // namespace
}  // namespace bimodal
