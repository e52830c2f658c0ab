// tools/bench/features: grid SIFT (shared/features) against plain OpenCV SIFT
// (cv::SIFT::create() defaults, detectAndCompute), as a user would call it,
// on the same real image: fountain-P11 frame 0000 (3072 x 2048) at full and
// at half resolution (the half-size image is made once, outside the timing,
// for the baseline; grid SIFT gets max_image_size = 1536 and downscales
// inside, as the mapper calls it).
//
// Time per image is the benchmark's own column (ms); counter: features per
// image. The data folder is
// $BIMODAL_DATA, else the CMake default; absent data is an error, not a skip.
#include <cstdlib>
#include <iostream>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/features/grid_sift.h"

namespace bimodal {
namespace {

const cv::Mat& Image(bool half) {
  static const cv::Mat full = [] {
    const char* root = std::getenv("BIMODAL_DATA");
    const std::string path = std::string(root ? root : BIMODAL_DEFAULT_DATA_DIR) +
                             "/vision/fountain-P11/images/0000.jpg";
    cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (image.empty()) {
      std::cerr << "features_bench: cannot read " << path << " (set BIMODAL_DATA)\n";
      std::exit(4);
    }
    return image;
  }();
  static const cv::Mat small = [] {
    cv::Mat image;
    cv::resize(full, image, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    return image;
  }();
  return half ? small : full;
}

void Report(benchmark::State& state, size_t features) {
  state.counters["features"] = static_cast<double>(features);
  state.counters["ms_per_image"] = benchmark::Counter(
      1e-3, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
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

// Argument 0: full resolution, 1: half.
BENCHMARK(BM_Features_GridSift)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Features_OpenCvSift)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace bimodal

BENCHMARK_MAIN();
