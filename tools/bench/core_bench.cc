// Kernels of the shared core against a baseline run side by side:
//   undistortion: Camera::PixelToNormalized vs cv::undistortPoints (same points)
//   projection:   Camera::NormalizedToPixel vs cv::projectPoints
//   map file:     DeserializeMap vs copying the same bytes (the floor of any reader);
//                 ReadMap of the file (page-cached) vs reading its bytes whole
//   CSV:          ParseReports of a measurement-report table vs ParseCsv alone
// Run: build/release/bin/core_bench [--benchmark_filter=...]; compare the pairs.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "shared/camera/camera.h"
#include "shared/map/map_file.h"
#include "shared/tables/csv.h"
#include "shared/tables/reports.h"
#include "shared/util/file.h"
#include "shared/util/random.h"
#include "tools/sim/sample_model.h"

namespace bimodal {
namespace {

constexpr int kPoints = 1000;

Camera BenchCamera() {
  Camera camera = DefaultSyntheticCamera();
  camera.distortion = {-0.28, 0.09, 0.001, -0.0005, -0.01};
  return camera;
}

std::vector<cv::Point2d> BenchPixels() {
  Random random(1);
  std::vector<cv::Point2d> pixels;
  for (int i = 0; i < kPoints; ++i)
    pixels.emplace_back(random.Uniform(0, 639), random.Uniform(0, 479));
  return pixels;
}

cv::Mat CameraMatrix(const Camera& camera) {
  return (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
}

void BM_Undistort_Project(benchmark::State& state) {
  const Camera camera = BenchCamera();
  const auto pixels = BenchPixels();
  for (auto _ : state) {
    for (const auto& pixel : pixels) {
      benchmark::DoNotOptimize(camera.PixelToNormalized({pixel.x, pixel.y}));
    }
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_Undistort_Project);

void BM_Undistort_OpenCvBaseline(benchmark::State& state) {
  const Camera camera = BenchCamera();
  const auto pixels = BenchPixels();
  const cv::Mat matrix = CameraMatrix(camera);
  std::vector<cv::Point2d> normalized;
  // Iterations chosen to reach ~1e-12 like PixelToNormalized does.
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-14);
  for (auto _ : state) {
    cv::undistortPoints(pixels, normalized, matrix, camera.distortion, cv::noArray(), cv::noArray(),
                        criteria);
    benchmark::DoNotOptimize(normalized.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_Undistort_OpenCvBaseline);

void BM_Project_Project(benchmark::State& state) {
  const Camera camera = BenchCamera();
  const auto pixels = BenchPixels();
  for (auto _ : state) {
    for (const auto& pixel : pixels) {
      benchmark::DoNotOptimize(camera.NormalizedToPixel({pixel.x / 1000.0, pixel.y / 1000.0}));
    }
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_Project_Project);

void BM_Project_OpenCvBaseline(benchmark::State& state) {
  const Camera camera = BenchCamera();
  std::vector<cv::Point3d> points;
  for (const auto& pixel : BenchPixels())
    points.emplace_back(pixel.x / 1000.0, pixel.y / 1000.0, 1.0);
  const cv::Mat matrix = CameraMatrix(camera);
  std::vector<cv::Point2d> projected;
  for (auto _ : state) {
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), matrix, camera.distortion,
                      projected);
    benchmark::DoNotOptimize(projected.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_Project_OpenCvBaseline);

// A map of 30 key frames and 20000 landmarks with 128-byte descriptors.
std::string BenchMapBytes() {
  SyntheticSceneOptions options;
  options.num_cameras = 30;
  options.num_points = 20000;
  Map map = SampleMap(MakeSyntheticScene(options), Geodetic{43.47, -80.54, 330.0});
  Random random(3);
  for (KeyFrame& frame : map.key_frames) {
    frame.descriptors.resize(static_cast<Eigen::Index>(frame.keypoints.size()), 128);
    for (Eigen::Index i = 0; i < frame.descriptors.size(); ++i) {
      frame.descriptors.data()[i] = static_cast<uint8_t>(random.UniformInt(0, 255));
    }
  }
  return SerializeMap(map);
}

void BM_MapRead_Deserialize(benchmark::State& state) {
  const std::string bytes = BenchMapBytes();
  for (auto _ : state) benchmark::DoNotOptimize(DeserializeMap(bytes, "bench"));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(bytes.size()));
}
BENCHMARK(BM_MapRead_Deserialize)->Unit(benchmark::kMillisecond);

void BM_MapRead_CopyBaseline(benchmark::State& state) {
  const std::string bytes = BenchMapBytes();
  for (auto _ : state) {
    std::string copy = bytes;
    benchmark::DoNotOptimize(copy.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(bytes.size()));
}
BENCHMARK(BM_MapRead_CopyBaseline)->Unit(benchmark::kMillisecond);

// The bench map written to a file of the temporary folder, removed at exit.
class BenchMapFile {
 public:
  BenchMapFile()
      : path_((std::filesystem::temp_directory_path() /
               ("core_bench-" + std::to_string(::getpid()) + ".map"))
                  .string()) {
    WriteFileAtomically(path_, BenchMapBytes());
  }
  BenchMapFile(const BenchMapFile&) = delete;
  BenchMapFile& operator=(const BenchMapFile&) = delete;
  ~BenchMapFile() {
    std::error_code error;
    std::filesystem::remove(path_, error);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void BM_MapRead_ReadMapFile(benchmark::State& state) {
  const BenchMapFile file;
  for (auto _ : state) benchmark::DoNotOptimize(ReadMap(file.path()));
  state.SetBytesProcessed(state.iterations() *
                          static_cast<int64_t>(std::filesystem::file_size(file.path())));
}
BENCHMARK(BM_MapRead_ReadMapFile)->Unit(benchmark::kMillisecond);

void BM_MapRead_ReadFileBaseline(benchmark::State& state) {
  const BenchMapFile file;
  for (auto _ : state) benchmark::DoNotOptimize(ReadFileToString(file.path()));
  state.SetBytesProcessed(state.iterations() *
                          static_cast<int64_t>(std::filesystem::file_size(file.path())));
}
BENCHMARK(BM_MapRead_ReadFileBaseline)->Unit(benchmark::kMillisecond);

// 10000 reports of 6 cells, like the Jiading NMR.
std::string BenchReportsCsv() {
  Random random(4);
  std::string csv = "report_id,track_id,time_s,cell_id,rss_dbm\n";
  for (int report = 0; report < 10000; ++report) {
    for (int cell = 0; cell < 6; ++cell) {
      csv += std::to_string(report) + ",t" + std::to_string(report / 500) + "," +
             std::to_string(2 * report) + ",6188-" + std::to_string(cell * 97 + report % 13) + "," +
             std::to_string(-51 - 2 * random.UniformInt(0, 30)) + "\n";
    }
  }
  return csv;
}

void BM_Reports_Parse(benchmark::State& state) {
  const std::string csv = BenchReportsCsv();
  for (auto _ : state) benchmark::DoNotOptimize(ParseReports(ParseCsv(csv, "bench.csv")));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(csv.size()));
}
BENCHMARK(BM_Reports_Parse)->Unit(benchmark::kMillisecond);

void BM_Reports_CsvOnlyBaseline(benchmark::State& state) {
  const std::string csv = BenchReportsCsv();
  for (auto _ : state) benchmark::DoNotOptimize(ParseCsv(csv, "bench.csv"));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(csv.size()));
}
BENCHMARK(BM_Reports_CsvOnlyBaseline)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bimodal

BENCHMARK_MAIN();
