// Determinism (issue 12): the same inputs and seed give byte-identical maps
// and results, single-threaded, through the commands as a user runs them: a
// map built twice from a short simulated street, and that street's shots and
// reports located twice, one shot at a time, tracked and smoothed. Ceres' solvers are
// multi-threaded only on request (BundleAdjustmentOptions::num_threads,
// default 1), and then not deterministic; nothing else in the product uses
// threads.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/util/file.h"
#include "tests/helpers/run_command.h"
#include "tests/helpers/temp_dir.h"
#include "tools/sim/options.h"
#include "tools/sim/simulate.h"

namespace bimodal {
namespace {

class DeterminismTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new testing::TempDir();
    SimulationOptions options = PresetOptions("sample");
    options.scene.block_length_m = 40.0;
    options.video.frames = 24;
    options.video.camera.width = 320;
    options.video.camera.height = 240;
    options.video.write_video = false;
    options.shots.count = 3;
    options.shots.occluded = 0;
    options.shots.per_track = 1;
    options.tracks.count = 1;
    options.tracks.reports = 12;
    Simulate(options, folder_->File("street"));
  }
  static void TearDownTestSuite() {
    delete folder_;
    folder_ = nullptr;
  }
  static std::string Street(const std::string& relative) {
    return folder_->File("street/" + relative);
  }
  // Runs `command arguments`, with {o} replaced by `output`, and returns the
  // output's bytes.
  static std::string Run(const std::string& command, std::string arguments,
                         const std::string& output) {
    arguments.replace(arguments.find("{o}"), 3, output);
    const testing::CommandResult result = testing::RunProjectCommand(command, arguments);
    EXPECT_EQ(result.exit_code, 0) << command << " " << arguments << "\n" << result.err;
    return ReadFileToString(output);
  }
  static testing::TempDir* folder_;
};

testing::TempDir* DeterminismTest::folder_ = nullptr;

TEST_F(DeterminismTest, SameInputsAndSeedGiveTheSameMapAndResults) {
  const std::string build = "build -q " + Street("frames") + " --intrinsics " +
                            Street("camera.yml") + " --geotags " + Street("geotags.csv") +
                            " --seed 3 -o {o}";
  const std::string map = Run("mapper", build, folder_->File("one.map"));
  ASSERT_FALSE(map.empty());
  EXPECT_TRUE(Run("mapper", build, folder_->File("two.map")) == map)
      << "two builds of one input differ";

  const std::string inputs = " --map " + folder_->File("one.map") + " --cells " +
                             Street("cells.csv") + " --reports " + Street("reports.csv") +
                             " --shots " + Street("shots.csv") + " --seed 5 -o {o}";
  const std::string shots = Run("localizer", "locate -q" + inputs, folder_->File("one.jsonl"));
  ASSERT_NE(shots.find("\"report_id\""), std::string::npos) << shots;
  EXPECT_EQ(Run("localizer", "locate -q" + inputs, folder_->File("two.jsonl")), shots);
  const std::string tracked =
      Run("localizer", "locate -q --track" + inputs, folder_->File("track-one.jsonl"));
  ASSERT_FALSE(tracked.empty());
  EXPECT_EQ(Run("localizer", "locate -q --track" + inputs, folder_->File("track-two.jsonl")),
            tracked);
  // Smoothed (the track's 12 reports, one with a shot): its own bytes again,
  // the forward filter's estimates those of --track alone, and the shots off
  // the track as --track gives them.
  const std::string smoothed =
      Run("localizer", "locate -q --track --smooth" + inputs, folder_->File("smooth-one.jsonl"));
  EXPECT_EQ(
      Run("localizer", "locate -q --track --smooth" + inputs, folder_->File("smooth-two.jsonl")),
      smoothed);
  const std::vector<nlohmann::json> plain = testing::ParseJsonLines(tracked);
  const std::vector<nlohmann::json> both = testing::ParseJsonLines(smoothed);
  ASSERT_EQ(both.size(), plain.size());
  int tracked_reports = 0, tracked_shots = 0;
  for (size_t i = 0; i < both.size(); ++i) {
    if (!both[i].contains("track_id")) {  // the shots off the track: as --track gives them
      EXPECT_EQ(both[i], plain[i]) << i;
      continue;
    }
    ASSERT_EQ(both[i]["estimates"][1]["method"], "filtered") << i;
    EXPECT_EQ(both[i]["estimates"][1]["location"], plain[i]["location"]) << i;
    EXPECT_EQ(both[i]["estimates"][1]["accuracy"], plain[i]["accuracy"]) << i;
    ++tracked_reports;
    tracked_shots += both[i].contains("vision") ? 1 : 0;
  }
  EXPECT_EQ(tracked_reports, 12);
  EXPECT_EQ(tracked_shots, 1);
}

}  // namespace
}  // namespace bimodal
