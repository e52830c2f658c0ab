// The key-frame rule on the simulator's sample video, with the points two
// frames share counted exactly from the truth model (facade corners seen by
// both): the chosen frames satisfy the rule and no later frame would have.
#include "mapper/key_frames.h"

#include <algorithm>
#include <iostream>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "shared/map/colmap_io.h"
#include "shared/util/error.h"
#include "tests/helpers/temp_dir.h"
#include "tools/sim/options.h"
#include "tools/sim/simulate.h"

namespace bimodal {
namespace {

// The sample's 150 frames, truth only (no images written), at 320 x 240.
std::vector<std::set<uint64_t>> SampleLandmarksPerFrame() {
  SimulationOptions options = PresetOptions("sample");
  options.scene.texture_folder = "";  // procedural facades: no opencv-doc needed
  options.video.camera.width = 320;
  options.video.camera.height = 240;
  options.video.write_frames = false;
  options.video.write_video = false;
  options.shots.count = 0;
  options.shots.occluded = 0;
  options.tracks.count = 0;
  testing::TempDir temp;
  Simulate(options, temp.File("sample"));
  const Map truth = ReadColmapText(temp.File("sample/truth/frames"));
  std::vector<std::set<uint64_t>> seen;
  for (const KeyFrame& frame : truth.key_frames) {
    std::set<uint64_t> ids;
    for (const uint64_t id : frame.landmark_ids) {
      if (id != kNoLandmark) ids.insert(id);
    }
    seen.push_back(std::move(ids));
  }
  return seen;
}

int Shared(const std::vector<std::set<uint64_t>>& seen, int a, int b) {
  std::vector<uint64_t> common;
  std::set_intersection(seen[static_cast<size_t>(a)].begin(), seen[static_cast<size_t>(a)].end(),
                        seen[static_cast<size_t>(b)].begin(), seen[static_cast<size_t>(b)].end(),
                        std::back_inserter(common));
  return static_cast<int>(common.size());
}

TEST(KeyFramesTest, SampleKeyFramesFollowTheRule) {
  const std::vector<std::set<uint64_t>> seen = SampleLandmarksPerFrame();
  ASSERT_EQ(seen.size(), 150u);
  const int n = static_cast<int>(seen.size());
  const auto shared = [&](int a, int b) { return Shared(seen, a, b); };
  for (const std::pair<int, int>& thresholds :
       std::vector<std::pair<int, int>>{{20, 5}, {40, 10}, {80, 20}}) {
    const int m = thresholds.first, nn = thresholds.second;
    KeyFrameOptions options;
    options.min_shared_last = m;
    options.min_shared_before = nn;
    options.patience = 0;  // the rule taken literally: every later frame is tried
    const std::vector<KeyFrameChoice> keys = SelectKeyFrames(n, shared, options);
    ASSERT_FALSE(keys.empty());
    EXPECT_EQ(keys.front().frame, 0);
    // With a patience of 8 frames the search stops in the U-turn at the
    // street's end, where the overlap dips and comes back: more key frames.
    KeyFrameOptions impatient = options;
    impatient.patience = 8;
    const size_t impatient_keys = SelectKeyFrames(n, shared, impatient).size();
    KeyFrameOptions by_default = options;
    by_default.patience = KeyFrameOptions().patience;
    const size_t default_keys = SelectKeyFrames(n, shared, by_default).size();
    int segments = 0;
    for (size_t k = 1; k < keys.size(); ++k) {
      const int last = keys[k - 1].frame;
      const int before = k >= 2 && !keys[k - 1].new_segment ? keys[k - 2].frame : -1;
      const int frame = keys[k].frame;
      ASSERT_GT(frame, last);
      EXPECT_EQ(keys[k].shared_last, shared(last, frame));
      const auto passes = [&](int j) {
        return shared(last, j) >= m && (before < 0 || shared(before, j) >= nn);
      };
      if (keys[k].new_segment) {
        // A break: not even the next frame passes, and it is the one taken.
        ++segments;
        EXPECT_EQ(frame, last + 1);
        EXPECT_FALSE(passes(frame));
      } else if (!passes(frame)) {
        // Only N failed for every frame: the next frame, linked by M.
        EXPECT_EQ(frame, last + 1);
        EXPECT_GE(shared(last, frame), m);
      }
      // No later frame, up to the end of the video, would have passed.
      for (int j = frame + 1; j < n; ++j) {
        EXPECT_FALSE(passes(j)) << "frame " << j << " passes after key frame " << frame << " (M "
                                << m << ", N " << nn << ")";
      }
    }
    std::cout << "[ measured ] M " << m << ", N " << nn << ": " << keys.size() << " key frames of "
              << n << ", " << segments << " new segments; " << impatient_keys
              << " with a patience of 8 frames, " << default_keys << " of " << by_default.patience
              << " (the default)\n";
  }
}

TEST(KeyFramesTest, BreaksStartSegmentsAndOptionsAreChecked) {
  // Frames 0-4 see one place, 5-9 another: 0 .. 4 share 50 points, across
  // the cut nothing.
  const auto shared = [](int a, int b) { return (a < 5) == (b < 5) ? 50 : 0; };
  KeyFrameOptions options;
  options.min_shared_last = 20;
  options.min_shared_before = 10;
  options.patience = 3;
  const std::vector<KeyFrameChoice> keys = SelectKeyFrames(10, shared, options);
  std::vector<int> frames;
  for (const KeyFrameChoice& key : keys) frames.push_back(key.frame);
  EXPECT_EQ(frames, std::vector<int>({0, 4, 5, 9}));
  EXPECT_TRUE(keys[2].new_segment);
  EXPECT_NE(keys[2].reason.find("new segment"), std::string::npos) << keys[2].reason;
  EXPECT_TRUE(SelectKeyFrames(0, shared, options).empty());
  EXPECT_EQ(SelectKeyFrames(1, shared, options).size(), 1u);
  options.patience = 0;  // to the end: the same here
  EXPECT_EQ(SelectKeyFrames(10, shared, options).size(), 4u);
  options.min_shared_last = 0;
  EXPECT_THROW(SelectKeyFrames(10, shared, options), ConfigError);
}

}  // namespace
}  // namespace bimodal
