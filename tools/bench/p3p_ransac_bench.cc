// Absolute-pose RANSAC: the project's EstimateAbsolutePose against OpenCV's
// cv::solvePnPRansac on the same correspondences (part of tools/bench/p3p;
// p3p_bench.cc holds the minimal solvers and BENCHMARK_MAIN).
//
// Problems: tools/sim/pose_problems.h, 200 points at 1-10 m in a 75 degree
// square image, f = 1000 px (principal point at the origin), 0.5 px noise on
// the inliers, 10%, 50% or 75% of the correspondences replaced by uniform
// pixels. Both estimators get the same threshold (4 px on the reprojection
// error), confidence 0.9999 and at most 10000 iterations. OpenCV runs with
//   P3P:     SOLVEPNP_P3P minimal samples (4 points), EPnP on the inliers;
//   AP3P:    SOLVEPNP_AP3P (Ke and Roumeliotis 2017), likewise;
//   default: SOLVEPNP_ITERATIVE, i.e. EPnP on 5-point samples and
//            Levenberg-Marquardt on the inliers.
// Ours: Lambda Twist on 3 points + 1 to disambiguate, LO-RANSAC, Ceres
// refinement with a Huber loss, and the covariance (default options);
// "no_refine" skips Ceres and the covariance; "self_calibrated" adds the
// localizer's refinement of k1 with the pose (RefinePoseAndIntrinsics, the
// focal length held) on these pinhole problems: its cost in time, and in
// accuracy where there is no distortion to find (a free k1 takes up some
// of the noise: the median centre error was 7 to 28% larger when added).
//
// Counters (over one pass on all problems of the ratio, outside the timing):
// median camera-centre error (m), median rotation error (deg), median
// inliers found, true inliers, success rate.
// Run: build/release/bin/p3p --benchmark_filter=PnPRansac
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "shared/camera/camera.h"
#include "shared/estimators/absolute_pose.h"
#include "shared/geometry/rigid3.h"
#include "tools/sim/pose_problems.h"

namespace bimodal {
namespace {

constexpr double kFocalPx = 1000.0;
constexpr double kThresholdPx = 4.0;
constexpr double kConfidence = 0.9999;
constexpr int kMaxIterations = 10000;
constexpr int kProblemsPerRatio = 30;
constexpr double kRadToDeg = 57.29577951308232;

struct Correspondences {
  PoseProblem problem;
  std::vector<cv::Point3d> object_points;
  std::vector<cv::Point2d> image_points;
};

const std::vector<Correspondences>& Problems(int outlier_percent) {
  static std::map<int, std::vector<Correspondences>> cache;
  auto [it, inserted] = cache.try_emplace(outlier_percent);
  if (!inserted) return it->second;
  PoseProblemOptions options;
  options.num_points = 200;
  options.focal_length_px = kFocalPx;
  options.pixel_noise_sigma_px = 0.5;
  options.outlier_ratio = outlier_percent / 100.0;
  for (PoseProblem& problem : MakePoseProblems(options, kProblemsPerRatio,
                                               1000 + static_cast<uint64_t>(outlier_percent))) {
    Correspondences c;
    for (size_t i = 0; i < problem.pixels.size(); ++i) {
      const Eigen::Vector3d& point = problem.points_in_world[i];
      c.object_points.emplace_back(point.x(), point.y(), point.z());
      c.image_points.emplace_back(problem.pixels[i].x(), problem.pixels[i].y());
    }
    c.problem = std::move(problem);
    it->second.push_back(std::move(c));
  }
  return it->second;
}

Camera BenchCamera() {
  Camera camera;
  camera.width = camera.height = 1536;
  camera.fx = camera.fy = kFocalPx;
  return camera;
}

struct Outcome {
  bool success = false;
  Rigid3d cam_from_world;
  int num_inliers = 0;
};

// `self_calibrate`: then RefinePoseAndIntrinsics as the localizer runs it
// on an EXIF shot (k1 refined, sigma 0.1; the focal length held).
Outcome RunOurs(const Correspondences& c, bool refine, bool self_calibrate = false) {
  AbsolutePoseOptions options;
  options.ransac.max_error = kThresholdPx;
  options.ransac.confidence = kConfidence;
  options.ransac.max_trials = kMaxIterations;
  options.refine = refine;
  options.estimate_covariance = refine;
  static const Camera camera = BenchCamera();
  AbsolutePoseResult result =
      EstimateAbsolutePose(camera, c.problem.pixels, c.problem.points_in_world, options);
  if (self_calibrate) {
    IntrinsicsPrior prior;
    prior.focal_sigma = 0.0;
    RefinePoseAndIntrinsics(camera, c.problem.pixels, c.problem.points_in_world, prior, options,
                            &result);
  }
  return {result.success, result.cam_from_world, static_cast<int>(result.num_inliers)};
}

Outcome RunOpenCv(const Correspondences& c, int flags) {
  const cv::Matx33d k(kFocalPx, 0.0, 0.0, 0.0, kFocalPx, 0.0, 0.0, 0.0, 1.0);
  cv::Mat rvec;
  cv::Mat tvec;
  std::vector<int> inliers;
  Outcome outcome;
  outcome.success =
      cv::solvePnPRansac(c.object_points, c.image_points, k, cv::noArray(), rvec, tvec, false,
                         kMaxIterations, kThresholdPx, kConfidence, inliers, flags);
  if (!outcome.success) return outcome;
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d rotation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rotation(i, j) = r(i, j);
  }
  outcome.cam_from_world =
      Rigid3d(Eigen::Quaterniond(rotation).normalized(),
              Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
  outcome.num_inliers = static_cast<int>(inliers.size());
  return outcome;
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Accuracy of one pass over the problems (failures count as infinite errors).
template <typename Run>
void SetAccuracyCounters(benchmark::State& state, const std::vector<Correspondences>& problems,
                         Run run) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  std::vector<double> center_errors, rotation_errors, inliers, true_inliers;
  int successes = 0;
  for (const Correspondences& c : problems) {
    const Outcome outcome = run(c);
    const Rigid3d& truth = c.problem.cam_from_world;
    successes += outcome.success;
    center_errors.push_back(
        outcome.success
            ? (CameraCenterInWorld(outcome.cam_from_world) - CameraCenterInWorld(truth)).norm()
            : kInfinity);
    rotation_errors.push_back(
        outcome.success ? RotationErrorRad(truth, outcome.cam_from_world) * kRadToDeg : kInfinity);
    inliers.push_back(outcome.num_inliers);
    true_inliers.push_back(static_cast<double>(
        std::count(c.problem.is_outlier.begin(), c.problem.is_outlier.end(), false)));
  }
  state.counters["pos_err_m"] = Median(center_errors);
  state.counters["rot_err_deg"] = Median(rotation_errors);
  state.counters["inliers"] = Median(inliers);
  state.counters["true_inl"] = Median(true_inliers);
  state.counters["success"] = static_cast<double>(successes) / static_cast<double>(problems.size());
}

template <typename Run>
void TimeEstimates(benchmark::State& state, Run run) {
  const std::vector<Correspondences>& problems = Problems(static_cast<int>(state.range(0)));
  size_t next = 0;
  for (auto _ : state) {
    Outcome outcome = run(problems[next]);
    benchmark::DoNotOptimize(outcome);
    next = (next + 1) % problems.size();
  }
  SetAccuracyCounters(state, problems, run);
}

void BM_PnPRansac_Ours(benchmark::State& state) {
  TimeEstimates(state, [](const Correspondences& c) { return RunOurs(c, true); });
}
void BM_PnPRansac_OursSelfCalibrated(benchmark::State& state) {
  TimeEstimates(state, [](const Correspondences& c) { return RunOurs(c, true, true); });
}
void BM_PnPRansac_OursNoRefine(benchmark::State& state) {
  TimeEstimates(state, [](const Correspondences& c) { return RunOurs(c, false); });
}
void BM_PnPRansac_OpenCvP3P(benchmark::State& state) {
  TimeEstimates(state, [](const Correspondences& c) { return RunOpenCv(c, cv::SOLVEPNP_P3P); });
}
void BM_PnPRansac_OpenCvAP3P(benchmark::State& state) {
  TimeEstimates(state, [](const Correspondences& c) { return RunOpenCv(c, cv::SOLVEPNP_AP3P); });
}
void BM_PnPRansac_OpenCvDefault(benchmark::State& state) {
  TimeEstimates(state,
                [](const Correspondences& c) { return RunOpenCv(c, cv::SOLVEPNP_ITERATIVE); });
}

// Outlier percentages.
void Ratios(benchmark::internal::Benchmark* benchmark) {
  benchmark->ArgName("outlier_pct")->Arg(10)->Arg(50)->Arg(75)->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_PnPRansac_Ours)->Apply(Ratios);
BENCHMARK(BM_PnPRansac_OursSelfCalibrated)->Apply(Ratios);
BENCHMARK(BM_PnPRansac_OursNoRefine)->Apply(Ratios);
BENCHMARK(BM_PnPRansac_OpenCvP3P)->Apply(Ratios);
BENCHMARK(BM_PnPRansac_OpenCvAP3P)->Apply(Ratios);
BENCHMARK(BM_PnPRansac_OpenCvDefault)->Apply(Ratios);

}  // namespace
}  // namespace bimodal
