// The front end on a short simulated street (20 frames at 320 x 240), and
// its refusals of bad input.
#include "mapper/front_end.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/geodesy/geodesy.h"
#include "shared/util/error.h"
#include "tests/helpers/run_command.h"
#include "tests/helpers/temp_dir.h"
#include "tools/sim/options.h"
#include "tools/sim/simulate.h"

namespace bimodal {
namespace {

class FrontEndTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    temp_ = new testing::TempDir();
    SimulationOptions options = PresetOptions("sample");
    options.scene.block_length_m = 40.0;
    options.video.frames = 20;
    options.video.camera.width = 320;
    options.video.camera.height = 240;
    options.shots.count = 0;
    options.shots.occluded = 0;
    options.tracks.count = 0;
    Simulate(options, temp_->File("street"));
  }
  static void TearDownTestSuite() { delete temp_; }
  static std::string Path(const std::string& relative) { return temp_->File("street/" + relative); }
  static testing::TempDir* temp_;
};

testing::TempDir* FrontEndTest::temp_ = nullptr;

TEST_F(FrontEndTest, FolderAndVideoGiveKeyFramesAndLinkedPairs) {
  for (const std::string input : {"frames", "video.mp4"}) {
    FrontEndOptions options;
    options.input = Path(input);
    options.intrinsics_path = Path("camera.yml");
    options.key_frames.min_shared_last = 60;
    options.key_frames.min_shared_before = 20;
    const FrontEndResult result = RunFrontEnd(options);
    ASSERT_EQ(result.frame_names.size(), 20u) << input;
    ASSERT_GE(result.key_frames.size(), 2u) << input;
    EXPECT_EQ(result.key_frames.front().frame, 0);
    for (size_t k = 1; k < result.key_frames.size(); ++k) {
      const KeyFrameChoice& key = result.key_frames[k];
      EXPECT_GT(key.frame, result.key_frames[k - 1].frame);
      if (!key.new_segment) {
        EXPECT_GE(key.shared_last, 60) << input;
      }
    }
    // Consecutive key frames are linked except across a break (20 frames
    // over 95 m: the U-turn at the street's end turns the camera by more
    // than its field of view between two frames); each frame follows the
    // last key frame at or before it.
    int segments = 0;
    for (const KeyFramePair& pair : result.pairs) {
      if (pair.kind == "sequential" && pair.key2 == pair.key1 + 1) {
        const bool starts_segment = result.key_frames[static_cast<size_t>(pair.key2)].new_segment;
        segments += starts_segment ? 1 : 0;
        EXPECT_EQ(pair.reason.empty(), !starts_segment) << input << " " << pair.reason;
      }
      EXPECT_EQ(pair.model, "essential");
    }
    EXPECT_LE(segments, 1) << input;
    for (size_t f = 0; f < result.key_of_frame.size(); ++f) {
      EXPECT_LE(result.key_frames[static_cast<size_t>(result.key_of_frame[f])].frame,
                static_cast<int>(f));
    }
    // Geotags at 1 Hz, keyed by frame: every frame from the first tag to the
    // last has one, the others interpolated.
    EXPECT_TRUE(result.geotags.empty() ||
                std::none_of(result.geotags.begin(), result.geotags.end(),
                             [](const auto& tag) { return tag.has_value(); }));
    options.geotags_path = Path("geotags.csv");
    const FrontEndResult tagged = RunFrontEnd(options);
    EXPECT_EQ(tagged.geotag_source, Path("geotags.csv"));
    int with_tag = 0;
    for (const auto& tag : tagged.geotags) with_tag += tag.has_value() ? 1 : 0;
    EXPECT_GE(with_tag, 18) << input;
    ASSERT_TRUE(tagged.geotags[0].has_value());
    EXPECT_FALSE(tagged.geotags[0]->interpolated);
    const nlohmann::json json = nlohmann::json::parse(FrontEndToJson(tagged));
    EXPECT_TRUE(json["key_frames"][0].contains("geotag"));
    EXPECT_EQ(json["frames"], 20);
    EXPECT_EQ(json["key_frames"].size(), result.key_frames.size());
    EXPECT_EQ(json["key_frames"][0]["reason"], "first frame");
  }
}

// The frames stream: with a patience of 3 the key-frame rule looks at most
// 3 failing frames past the best one, so what is held at once is the key
// frames chosen so far and the frames from the last key frame to the
// furthest looked at (one key-frame step plus the patience and one more),
// not the 20 frames.
TEST_F(FrontEndTest, FramesStreamThroughTheKeyFrameRule) {
  FrontEndOptions options;
  options.input = Path("video.mp4");
  options.intrinsics_path = Path("camera.yml");
  options.key_frames.min_shared_last = 60;
  options.key_frames.min_shared_before = 20;
  options.key_frames.patience = 3;
  const FrontEndResult result = RunFrontEnd(options);
  ASSERT_EQ(result.frame_names.size(), 20u);
  ASSERT_GE(result.key_frames.size(), 3u);
  int widest_step = 0;
  for (size_t k = 1; k < result.key_frames.size(); ++k) {
    widest_step =
        std::max(widest_step, result.key_frames[k].frame - result.key_frames[k - 1].frame);
  }
  EXPECT_GE(result.max_frames_held, 2);
  EXPECT_LE(result.max_frames_held, static_cast<int>(result.key_frames.size()) + widest_step +
                                        options.key_frames.patience + 1);
  EXPECT_LT(result.max_frames_held, 20);
  EXPECT_EQ(result.key_features.size(), result.key_frames.size());
  const nlohmann::json json = nlohmann::json::parse(FrontEndToJson(result));
  EXPECT_EQ(json["max_frames_held"], result.max_frames_held);

  // Every frame held (every_frame): all 20 are key frames.
  options.key_frames.every_frame = true;
  const FrontEndResult all = RunFrontEnd(options);
  EXPECT_EQ(all.key_frames.size(), 20u);
  EXPECT_EQ(all.max_frames_held, 20);
}

// Horizontal metres between the geotags of key frames a and b; nullopt
// unless both have one.
std::optional<double> GeotagDistance(const FrontEndResult& result, int a, int b) {
  const auto& tag_a = result.geotags[static_cast<size_t>(result.key_frames[a].frame)];
  const auto& tag_b = result.geotags[static_cast<size_t>(result.key_frames[b].frame)];
  if (!tag_a || !tag_b) return std::nullopt;
  return EnuFrame(tag_a->position).ToEnu(tag_b->position).head<2>().norm();
}

// Every frame a key frame (20 over the street's 95 m), so that each has loop
// candidates to choose. Ungated, some lie farther apart than 10 m plus three
// times their geotags' combined accuracy; gated at 10 m, none does, and the
// pairs kept out are counted as the geotags say. Without geotags nothing is
// gated.
TEST_F(FrontEndTest, GeotagsGateLoopCandidates) {
  FrontEndOptions options;
  options.input = Path("frames");
  options.intrinsics_path = Path("camera.yml");
  options.geotags_path = Path("geotags.csv");
  options.key_frames.every_frame = true;
  // Whether key frames a and b lie beyond `radius` plus three times their
  // geotags' combined accuracy (3 m each here).
  const auto beyond = [](const FrontEndResult& result, int a, int b, double radius) {
    const auto distance = GeotagDistance(result, a, b);
    EXPECT_TRUE(distance.has_value());
    const auto& tag_a = result.geotags[static_cast<size_t>(result.key_frames[a].frame)];
    const auto& tag_b = result.geotags[static_cast<size_t>(result.key_frames[b].frame)];
    EXPECT_GT(tag_a->accuracy_m, 0);
    return distance.value_or(0) > radius + 3.0 * std::hypot(tag_a->accuracy_m, tag_b->accuracy_m);
  };
  const auto loops_beyond = [&](const FrontEndResult& result, double radius) {
    return std::count_if(result.pairs.begin(), result.pairs.end(), [&](const KeyFramePair& pair) {
      return pair.kind == "loop" && beyond(result, pair.key1, pair.key2, radius);
    });
  };
  options.loop_radius_m = 0;
  const FrontEndResult ungated = RunFrontEnd(options);
  ASSERT_EQ(ungated.key_frames.size(), 20u);
  EXPECT_EQ(ungated.loop_pairs_beyond_radius, 0);
  EXPECT_GT(loops_beyond(ungated, 10.0), 0);

  options.loop_radius_m = 10.0;
  const FrontEndResult gated = RunFrontEnd(options);
  EXPECT_EQ(loops_beyond(gated, 10.0), 0);
  EXPECT_GT(std::count_if(gated.pairs.begin(), gated.pairs.end(),
                          [](const KeyFramePair& pair) { return pair.kind == "loop"; }),
            0);
  // The pairs kept out: every pair farther apart than the sequential
  // neighbours (2) and beyond reach, counted from the geotags.
  int64_t expected_beyond = 0;
  for (int a = 0; a < 20; ++a) {
    for (int b = a + options.sequential_neighbours + 1; b < 20; ++b) {
      expected_beyond += beyond(gated, a, b, 10.0) ? 1 : 0;
    }
  }
  EXPECT_GT(expected_beyond, 0);
  EXPECT_EQ(gated.loop_pairs_beyond_radius, expected_beyond);
  const nlohmann::json json = nlohmann::json::parse(FrontEndToJson(gated));
  EXPECT_EQ(json["loop_radius_m"], 10.0);
  EXPECT_EQ(json["loop_pairs_beyond_radius"], gated.loop_pairs_beyond_radius);

  options.geotags_path.clear();
  const FrontEndResult untagged = RunFrontEnd(options);
  EXPECT_EQ(untagged.loop_pairs_beyond_radius, 0);
}

TEST_F(FrontEndTest, BadInputIsRefusedAndNothingIsWritten) {
  FrontEndOptions options;
  options.input = temp_->File("missing.mp4");
  EXPECT_THROW(RunFrontEnd(options), IoError);
  std::filesystem::create_directories(temp_->File("empty"));
  options.input = temp_->File("empty");
  EXPECT_THROW(RunFrontEnd(options), InputError);
  testing::WriteTextFile(temp_->File("broken.mp4"), "not a video at all");
  options.input = temp_->File("broken.mp4");
  EXPECT_ANY_THROW(RunFrontEnd(options));
  // Intrinsics for another image size.
  testing::WriteTextFile(temp_->File("camera.yml"),
                         "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                         "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                         "   data: [ 500., 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]\n");
  options.input = Path("frames");
  options.intrinsics_path = temp_->File("camera.yml");
  EXPECT_THROW(RunFrontEnd(options), InputError);

  // Geotags that name no frame of the input.
  testing::WriteTextFile(temp_->File("far.csv"), "frame,lat,lon\n500,43.47,-80.54\n");
  options.intrinsics_path.clear();
  options.geotags_path = temp_->File("far.csv");
  EXPECT_THROW(RunFrontEnd(options), InputError);

  // The command: exit codes, the input named, no output written.
  const std::string out = temp_->File("out.json");
  const testing::CommandResult missing =
      testing::RunProjectCommand("mapper", "match " + temp_->File("missing.mp4") + " -o " + out);
  EXPECT_EQ(missing.exit_code, 4) << missing.err;
  EXPECT_NE(missing.err.find("missing.mp4"), std::string::npos) << missing.err;
  const testing::CommandResult empty =
      testing::RunProjectCommand("mapper", "match " + temp_->File("empty") + " -o " + out);
  EXPECT_EQ(empty.exit_code, 3) << empty.err;
  EXPECT_NE(empty.err.find("no images"), std::string::npos) << empty.err;
  const testing::CommandResult far = testing::RunProjectCommand(
      "mapper", "match " + Path("frames") + " --geotags " + temp_->File("far.csv") + " -o " + out);
  EXPECT_EQ(far.exit_code, 3) << far.err;
  EXPECT_NE(far.err.find("far.csv"), std::string::npos) << far.err;
  EXPECT_FALSE(std::filesystem::exists(out));

  // A frame whose header claims 20000 x 20000 pixels (1.2 GB decoded) is
  // refused from its header; a limit that is not positive is refused at once.
  std::filesystem::create_directories(temp_->File("huge"));
  testing::WriteJpegClaimingSize(Path("frames/frame_00000.jpg"), 20000, 20000,
                                 temp_->File("huge/frame_00000.jpg"));
  const testing::CommandResult huge =
      testing::RunProjectCommand("mapper", "match " + temp_->File("huge") + " -o " + out);
  EXPECT_EQ(huge.exit_code, 3) << huge.err;
  EXPECT_NE(huge.err.find("huge/frame_00000.jpg"), std::string::npos) << huge.err;
  EXPECT_NE(huge.err.find("20000x20000"), std::string::npos) << huge.err;
  const testing::CommandResult zero = testing::RunProjectCommand(
      "mapper", "match " + Path("frames") + " --max-image-pixels 0 -o " + out);
  EXPECT_EQ(zero.exit_code, 5) << zero.err;
  EXPECT_NE(zero.err.find("--max-image-pixels"), std::string::npos) << zero.err;
  const testing::CommandResult radius = testing::RunProjectCommand(
      "mapper", "match " + Path("frames") + " --loop-radius -1 -o " + out);
  EXPECT_EQ(radius.exit_code, 5) << radius.err;
  EXPECT_NE(radius.err.find("--loop-radius"), std::string::npos) << radius.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace bimodal
