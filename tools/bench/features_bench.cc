// tools/bench/features: grid SIFT (shared/features) against plain OpenCV SIFT
// (cv::SIFT::create() defaults, detectAndCompute), as a user would call it,
// on the same real image: fountain-P11 frame 0000 (3072 x 2048) at full and
// at half resolution (the half-size image is made once, outside the timing,
// for the baseline; grid SIFT gets max_image_size = 1536 and downscales
// inside, as the mapper calls it).
//
// Time per image is the benchmark's own column (ms); counter: features per
// image. Signature distances (ns per pair): the distance up to rotation
// against the upright one. The data folder is
// $BIMODAL_DATA, else the CMake default; absent data is an error, not a skip.
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/features/grid_sift.h"
#include "shared/features/matching.h"
#include "shared/features/signature.h"

namespace bimodal {
namespace {

cv::Mat ReadFountain(const std::string& name) {
  const char* root = std::getenv("BIMODAL_DATA");
  const std::string path =
      std::string(root ? root : BIMODAL_DEFAULT_DATA_DIR) + "/vision/fountain-P11/images/" + name;
  cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) {
    std::cerr << "features_bench: cannot read " << path << " (set BIMODAL_DATA)\n";
    std::exit(4);
  }
  return image;
}

const cv::Mat& Image(bool half) {
  static const cv::Mat full = ReadFountain("0000.jpg");
  static const cv::Mat small = [] {
    cv::Mat image;
    cv::resize(full, image, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    return image;
  }();
  return half ? small : full;
}

void Report(benchmark::State& state, size_t features) {
  state.counters["features"] = static_cast<double>(features);
}

void BM_Features_GridSift(benchmark::State& state) {
  const bool half = state.range(0) == 1;
  GridSiftOptions options;
  options.max_image_size = half ? 1536 : 0;
  size_t features = 0;
  for (auto _ : state) {
    const Features result = ExtractGridSift(Image(false), options);
    features = result.keypoints.size();
    benchmark::DoNotOptimize(result.descriptors.data());
  }
  Report(state, features);
}

void BM_Features_OpenCvSift(benchmark::State& state) {
  const cv::Mat& image = Image(state.range(0) == 1);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  size_t features = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    sift->detectAndCompute(image, cv::noArray(), keypoints, descriptors);
    features = keypoints.size();
    benchmark::DoNotOptimize(descriptors.data);
  }
  Report(state, features);
}

// Matching two neighbouring frames (0000 and 0001 at half size, grid SIFT
// features made once): the project's ratio + mutual matching against
// OpenCV's plain BFMatcher knnMatch with the ratio test alone.
const std::pair<Features, Features>& FountainPair() {
  static const std::pair<Features, Features> pair = [] {
    GridSiftOptions options;
    options.max_image_size = 1536;
    return std::make_pair(ExtractGridSift(ReadFountain("0000.jpg"), options),
                          ExtractGridSift(ReadFountain("0001.jpg"), options));
  }();
  return pair;
}

cv::Mat AsFloat(const DescriptorMatrix& descriptors) {
  cv::Mat floats;
  cv::Mat(static_cast<int>(descriptors.rows()), 128, CV_8U,
          const_cast<uint8_t*>(descriptors.data()))
      .convertTo(floats, CV_32F);
  return floats;
}

void BM_Match_RatioMutual(benchmark::State& state) {
  const auto& pair = FountainPair();
  size_t matches = 0;
  for (auto _ : state) {
    matches =
        MatchDescriptors(pair.first.descriptors, pair.second.descriptors, MatchOptions()).size();
  }
  state.counters["matches"] = static_cast<double>(matches);
  state.counters["features"] = static_cast<double>(pair.first.keypoints.size());
}

void BM_Match_OpenCvRatio(benchmark::State& state) {
  const auto& pair = FountainPair();
  const cv::Mat a = AsFloat(pair.first.descriptors), b = AsFloat(pair.second.descriptors);
  size_t matches = 0;
  for (auto _ : state) {
    std::vector<std::vector<cv::DMatch>> knn;
    cv::BFMatcher(cv::NORM_L2).knnMatch(a, b, knn, 2);
    matches = 0;
    for (const auto& m : knn) matches += m.size() == 2 && m[0].distance < 0.8f * m[1].distance;
  }
  state.counters["matches"] = static_cast<double>(matches);
}

// Retrieval signatures (words, 10 bits, 4 x 4 cells: 2 KiB each) of the
// pair: the mapper ranks loop candidates by the distance up to rotation
// (four cell layouts); the baseline is the upright, cell-by-cell distance.
const std::pair<std::vector<uint8_t>, std::vector<uint8_t>>& FountainSignatures() {
  static const auto signatures = [] {
    const auto& pair = FountainPair();
    return std::make_pair(ComputeSignature(pair.first, 16, SignatureOptions()),
                          ComputeSignature(pair.second, 16, SignatureOptions()));
  }();
  return signatures;
}

void BM_Signature_UprightBaseline(benchmark::State& state) {
  const auto& [a, b] = FountainSignatures();
  for (auto _ : state) benchmark::DoNotOptimize(SignatureDistance(a, b));
}

void BM_Signature_UpToRotation(benchmark::State& state) {
  const auto& [a, b] = FountainSignatures();
  for (auto _ : state) benchmark::DoNotOptimize(SignatureDistanceUpToRotation(a, b, 4, 4));
}

BENCHMARK(BM_Signature_UprightBaseline);
BENCHMARK(BM_Signature_UpToRotation);
BENCHMARK(BM_Match_RatioMutual)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Match_OpenCvRatio)->Unit(benchmark::kMillisecond);

// Argument 0: full resolution, 1: half.
BENCHMARK(BM_Features_GridSift)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Features_OpenCvSift)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace bimodal

BENCHMARK_MAIN();
