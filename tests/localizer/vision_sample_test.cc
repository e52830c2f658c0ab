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

struct Tally {
  int clear = 0, clear_within = 0;                     // unoccluded shots; within 0.5 m
  int heavy = 0, heavy_right = 0, heavy_rejected = 0;  // more than half occluded
  int accepted = 0, covered = 0, confidently_wrong = 0;
};

// Scores `results` (JSON Lines of localizer vision) against the true shot
// poses and occluded fractions of the simulated scenario in `folder`.
Tally Score(const std::string& folder, const std::string& results) {
  const Map truth = ReadColmapText(folder + "/truth/shots");
  std::map<std::string, Eigen::Vector3d> true_center;
  for (const KeyFrame& frame : truth.key_frames) {
    true_center[frame.name] = CameraCenterInWorld(frame.cam_from_map);
  }
  const CsvTable occlusion = ReadCsvFile(folder + "/truth/occlusion.csv");
  std::map<std::string, double> occluded;
  for (size_t row = 0; row < occlusion.num_rows(); ++row) {
    occluded[occlusion.GetString(row, "image")] = occlusion.GetDouble(row, "occluded_fraction");
  }
  Tally t;
  std::ifstream in(results);
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json r = nlohmann::json::parse(line);
    const std::string image = r.at("image");
    EXPECT_TRUE(true_center.count(image)) << image;
    const bool placed = r.at("vision").at("status") == "accepted";
    double error = INFINITY, accuracy = 0.0;
    if (placed) {
      const auto& p = r.at("pose").at("position_in_map");
      error = (Eigen::Vector3d(p[0], p[1], p[2]) - true_center[image]).norm();
      accuracy = r.at("accuracy");
      ++t.accepted;
      t.covered += error <= accuracy ? 1 : 0;
      // Wrong by more than 5 m with a radius that does not say so.
      if (error > 5.0 && accuracy < error) ++t.confidently_wrong;
    }
    std::cout << "[ measured ] " << image << " occluded " << occluded[image] << ": "
              << r.at("vision").at("status") << ", error " << error << " m ("
              << r.at("vision").at("reason") << ")\n";
    if (occluded[image] == 0.0) {
      ++t.clear;
      t.clear_within += error <= 0.5 ? 1 : 0;
    } else if (occluded[image] > 0.5) {
      ++t.heavy;
      t.heavy_right += placed && (error <= 0.5 || error <= accuracy) ? 1 : 0;
      t.heavy_rejected += placed ? 0 : 1;
    }
  }
  return t;
}

TEST(VisionSampleTest, ShotsOfTheSampleScene) {
  const testing::TempDir dir;
  const std::string sample = dir.File("sample"), heavy = dir.File("heavy");
  const auto run = [](const std::string& command, const std::string& arguments) {
    testing::CommandResult result = testing::RunProjectCommand(command, arguments + " -q");
    EXPECT_EQ(result.exit_code, 0) << command << " " << arguments << "\n" << result.err;
    return result;
  };
  run("simulate", sample + " --preset sample --seed 1");
  // The same street and video (the same seed), other shots: 20 with people
  // and cars covering 50 to 90% of them (the preset's cover at most 60%).
  run("simulate",
      heavy + " --preset sample --seed 1 --set shots.count=20 --set shots.occluded=20 " +
          "--set shots.occluded_fraction_min=0.5 --set shots.occluded_fraction_max=0.9");
  run("mapper", "build " + sample + "/frames --intrinsics " + sample + "/camera.yml --geotags " +
                    sample + "/geotags.csv --every-frame --no-frames -o " + dir.File("map"));
  run("mapper", "align " + dir.File("map") + " --reference " + sample +
                    "/truth/frames --origin 43.4723,-80.5449,330 --max-error 2 -o " +
                    dir.File("aligned"));
  for (const std::string& folder : {sample, heavy}) {
    run("localizer", "vision --map " + dir.File("aligned") + " --shots " + folder +
                         "/shots.csv -o " + folder + "/results.jsonl");
  }
  if (HasFailure()) return;

  const Tally preset = Score(sample, sample + "/results.jsonl");
  const Tally occluded = Score(heavy, heavy + "/results.jsonl");
  for (const auto& [label, t] : {std::pair<std::string, Tally>{"sample preset", preset},
                                 std::pair<std::string, Tally>{"heavy occlusion", occluded}}) {
    std::cout << "[ measured ] " << label << ": " << t.clear_within << " of " << t.clear
              << " unoccluded shots within 0.5 m; " << t.heavy << " more than half occluded ("
              << t.heavy_right << " right, " << t.heavy_rejected << " rejected); " << t.accepted
              << " accepted, " << t.covered << " within their accuracy radius; "
              << t.confidently_wrong << " confidently wrong by more than 5 m\n";
    // Never more than 5 m wrong with a radius that hides it.
    EXPECT_EQ(t.confidently_wrong, 0) << label;
  }
  // The issue: 90% of the unoccluded shots within 0.5 m; the heavily
  // occluded ones right (within 0.5 m or their radius) or rejected. The
  // radius's coverage is reported, not held: the landmarks' own errors are
  // not modelled (vision.h).
  ASSERT_GT(preset.clear, 0);
  EXPECT_GE(preset.clear_within, 0.9 * preset.clear);
  ASSERT_GE(occluded.heavy, 5);
  EXPECT_EQ(occluded.heavy_right + occluded.heavy_rejected, occluded.heavy);
}

}  // namespace
}  // namespace bimodal
