// Retrieval signatures on real sequences with ground-truth poses: each
// frame's nearest frame by pose must rank among the 3 nearest by signature
// distance for at least 90% of frames (issue 5).
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "shared/features/signature.h"
#include "shared/map/colmap_io.h"
#include "tests/helpers/test_data.h"

namespace bimodal {
namespace {

struct Frame {
  Eigen::Vector3d centre;
  Features features;
};

std::vector<Frame> LoadSequence(const std::string& folder, int max_image_size) {
  const Map truth = ReadColmapText(testing::DataPath(folder + "/gt"));
  GridSiftOptions options;
  options.max_image_size = max_image_size;
  std::vector<Frame> frames;
  for (const KeyFrame& key_frame : truth.key_frames) {
    const cv::Mat image =
        cv::imread(testing::DataPath(folder + "/images/" + key_frame.name), cv::IMREAD_GRAYSCALE);
    EXPECT_FALSE(image.empty()) << key_frame.name;
    frames.push_back(
        {CameraCenterInWorld(key_frame.cam_from_map), ExtractGridSift(image, options)});
  }
  return frames;
}

// The share of frames whose nearest frame by camera centre is among the
// three nearest by `distance`.
template <typename Distance>
double TopThreeRate(const std::vector<Frame>& frames, const SignatureOptions& options,
                    Distance distance) {
  std::vector<std::vector<uint8_t>> signatures;
  for (const Frame& frame : frames)
    signatures.push_back(ComputeSignature(frame.features, 16, options));
  int hits = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    size_t nearest = i == 0 ? 1 : 0;
    std::vector<std::pair<int, size_t>> ranked;
    for (size_t j = 0; j < frames.size(); ++j) {
      if (j == i) continue;
      if ((frames[j].centre - frames[i].centre).norm() <
          (frames[nearest].centre - frames[i].centre).norm()) {
        nearest = j;
      }
      ranked.emplace_back(distance(signatures[i], signatures[j]), j);
    }
    std::sort(ranked.begin(), ranked.end());
    for (size_t r = 0; r < 3 && r < ranked.size(); ++r) hits += ranked[r].second == nearest ? 1 : 0;
  }
  return static_cast<double>(hits) / frames.size();
}

void Measure(const std::string& folder, int max_image_size) {
  const std::vector<Frame> frames = LoadSequence(folder, max_image_size);
  ASSERT_GE(frames.size(), 5u);
  const auto cellwise = [](const auto& a, const auto& b) { return SignatureDistance(a, b); };
  const auto anycell = [](const auto& a, const auto& b) {
    return SignatureDistanceAnyCell(a, b, 16);
  };
  const auto turned = [](const auto& a, const auto& b) {
    return SignatureDistanceUpToRotation(a, b, 4, 4);
  };
  for (const int bits : {8, 10, 12}) {
    SignatureOptions words;
    words.word_bits = bits;
    std::cout << "[ measured ] " << folder << " words " << bits << " bits: cell-wise "
              << TopThreeRate(frames, words, cellwise) << ", any cell "
              << TopThreeRate(frames, words, anycell) << "\n";
  }
  SignatureOptions gist;
  gist.kind = SignatureKind::kGist;
  std::cout << "[ measured ] " << folder << " gist: cell-wise "
            << TopThreeRate(frames, gist, cellwise) << "\n";
  const double upright = TopThreeRate(frames, SignatureOptions(), cellwise);
  const double up_to_rotation = TopThreeRate(frames, SignatureOptions(), turned);
  std::cout << "[ measured ] " << folder << " words 10 bits: up to rotation " << up_to_rotation
            << "\n";
  EXPECT_GE(upright, 0.9);
  // What the mapper ranks loop candidates by: the turned layouts must not
  // crowd out the upright neighbours.
  EXPECT_GE(up_to_rotation, upright);
}

TEST(SignatureRealDataTest, TempleRingNeighboursRankInTheTopThree) {
  BIMODAL_REQUIRE_DATA("vision/templering/gt");
  Measure("vision/templering", 0);
}

TEST(SignatureRealDataTest, FountainNeighboursRankInTheTopThree) {
  BIMODAL_REQUIRE_DATA("vision/fountain-P11/gt");
  Measure("vision/fountain-P11", 1536);
}

}  // namespace
}  // namespace bimodal
