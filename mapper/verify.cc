#include "mapper/verify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "shared/estimators/two_view.h"
#include "shared/util/error.h"

namespace bimodal {
namespace {

cv::Mat AsPoints(const std::vector<Eigen::Vector2d>& pixels) {
  cv::Mat points(static_cast<int>(pixels.size()), 2, CV_64F);
  for (size_t i = 0; i < pixels.size(); ++i) {
    points.at<double>(static_cast<int>(i), 0) = pixels[i].x();
    points.at<double>(static_cast<int>(i), 1) = pixels[i].y();
  }
  return points;
}

std::vector<char> ToInliers(const cv::Mat& model, const cv::Mat& mask, size_t n) {
  std::vector<char> inliers(n, 0);
  if (model.empty() || mask.empty()) return inliers;
  for (size_t i = 0; i < n; ++i) inliers[i] = mask.at<uchar>(static_cast<int>(i)) != 0 ? 1 : 0;
  return inliers;
}

// OpenCV's USAC, seeded per call, single-threaded.
cv::UsacParams Usac(const VerifyOptions& options, double threshold) {
  cv::UsacParams params;
  params.threshold = threshold;
  params.confidence = options.confidence;
  params.maxIterations = options.max_iterations;
  params.randomGeneratorState = static_cast<int>(options.seed % 2147483647ULL);
  params.sampler = cv::SAMPLING_UNIFORM;
  params.score = cv::SCORE_METHOD_MAGSAC;
  params.loMethod = cv::LOCAL_OPTIM_SIGMA;
  params.loIterations = 10;
  params.loSampleSize = 20;
  params.isParallel = false;
  return params;
}

struct Model {
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Zero();
  std::vector<char> inliers;
  bool found = false;
};

Model ToModel(const cv::Mat& matrix, const cv::Mat& mask, size_t n) {
  Model model;
  model.inliers = ToInliers(matrix, mask, n);
  if (matrix.rows != 3 || matrix.cols != 3) return model;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) model.matrix(r, c) = matrix.at<double>(r, c);
  }
  model.found = model.matrix.allFinite();
  return model;
}

// Torr's (1998) geometric robust information criterion: the truncated
// squared residuals in units of sigma^2 plus penalties for the model's
// dimension d (of its manifold in the 4-D space of correspondences) and its
// k parameters. Lower is better; it compares F (d 3, k 7) and H (d 2, k 8)
// fairly where inlier counts cannot: on a plane F is degenerate and admits
// false matches near its epipolar lines.
double Gric(const std::vector<double>& squared_residuals, double sigma, int d, int k) {
  constexpr double kR = 4.0;  // dimension of the data: two image points
  const double n = static_cast<double>(squared_residuals.size());
  double sum = 0.0;
  for (const double e2 : squared_residuals) sum += std::min(e2 / (sigma * sigma), 2.0 * (kR - d));
  return sum + std::log(kR) * d * n + std::log(kR * n) * k;
}

// Sampson's first-order distance to x2' F x1 = 0, squared, in px^2.
double SampsonSquared(const Eigen::Matrix3d& f, const Eigen::Vector2d& p1,
                      const Eigen::Vector2d& p2) {
  const Eigen::Vector3d x1 = p1.homogeneous(), x2 = p2.homogeneous();
  const Eigen::Vector3d fx1 = f * x1, ftx2 = f.transpose() * x2;
  const double e = x2.dot(fx1);
  const double denominator = fx1.head<2>().squaredNorm() + ftx2.head<2>().squaredNorm();
  return denominator > 0.0 ? e * e / denominator : std::numeric_limits<double>::infinity();
}

// A quarter of the symmetric transfer error, squared: the squared 4-D
// distance to the homography's manifold, to first order (a one-image error
// r is shared between both images: |r|^2 / 2 in 4-D, and the symmetric
// transfer error counts 2 |r|^2), on the same scale as Sampson's for F.
double TransferSquared(const Eigen::Matrix3d& h, const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& p2) {
  const Eigen::Vector3d forward = h * p1.homogeneous();
  const Eigen::Vector3d backward = h.inverse() * p2.homogeneous();
  const double e =
      (forward.hnormalized() - p2).squaredNorm() + (backward.hnormalized() - p1).squaredNorm();
  return std::isfinite(e) ? 0.25 * e : std::numeric_limits<double>::infinity();
}

}  // namespace

void VerifyOptions::Check() const {
  CheckOption(max_error_px > 0, "verify max_error_px must be > 0");
  CheckOption(homography_error_px > 0, "verify homography_error_px must be > 0");
  CheckOption(planar_inlier_ratio > 0 && planar_inlier_ratio <= 1,
              "verify planar_inlier_ratio must be in (0, 1]");

  CheckOption(min_inliers >= 8, "verify min_inliers must be >= 8");
  CheckOption(confidence > 0 && confidence < 1, "verify confidence must be in (0, 1)");
  CheckOption(max_iterations >= 1, "verify max_iterations must be >= 1");
}

VerifiedMatches VerifyMatches(const Features& features1, const Features& features2,
                              const std::vector<FeatureMatch>& matches, const Camera* camera1,
                              const Camera* camera2, const VerifyOptions& options) {
  options.Check();
  VerifiedMatches result;
  const bool calibrated = camera1 != nullptr && camera2 != nullptr;
  result.model = calibrated ? "essential" : "fundamental";
  result.candidates = static_cast<int>(matches.size());
  if (static_cast<int>(matches.size()) < options.min_inliers) {
    result.reason = std::to_string(matches.size()) + " matches, fewer than " +
                    std::to_string(options.min_inliers);
    return result;
  }
  std::vector<Eigen::Vector2d> pixels1, pixels2;
  for (const FeatureMatch& m : matches) {
    const Keypoint& a = features1.keypoints[static_cast<size_t>(m.index1)];
    const Keypoint& b = features2.keypoints[static_cast<size_t>(m.index2)];
    pixels1.emplace_back(a.x, a.y);
    pixels2.emplace_back(b.x, b.y);
  }
  std::vector<char> inliers;
  if (calibrated) {
    TwoViewOptions two_view;
    two_view.max_error_px = options.max_error_px;
    two_view.confidence = options.confidence;
    two_view.max_iterations = options.max_iterations;
    two_view.seed = options.seed;
    two_view.min_num_inliers = options.min_inliers;
    const TwoViewResult pose = EstimateRelativePose(*camera1, pixels1, *camera2, pixels2, two_view);
    // A pure rotation is a linked pair all the same (no baseline is a
    // problem for triangulation, not for matching).
    if (pose.success || pose.status == TwoViewStatus::kPureRotation) inliers = pose.inlier_mask;
  } else {
    // Uncalibrated: F, and H for a plane or a pure rotation, where F is
    // degenerate; the one GRIC prefers gives the inliers. (The five-point
    // essential matrix is not degenerate on a plane.)
    const cv::Mat points1 = AsPoints(pixels1), points2 = AsPoints(pixels2);
    cv::Mat f_mask, h_mask;
    const Model f = ToModel(
        cv::findFundamentalMat(points1, points2, f_mask, Usac(options, options.max_error_px)),
        f_mask, pixels1.size());
    const Model h = ToModel(
        cv::findHomography(points1, points2, h_mask, Usac(options, options.homography_error_px)),
        h_mask, pixels1.size());
    inliers = f.inliers;
    if (h.found) {
      std::vector<double> f_residuals, h_residuals;
      for (size_t i = 0; i < pixels1.size(); ++i) {
        if (f.found) f_residuals.push_back(SampsonSquared(f.matrix, pixels1[i], pixels2[i]));
        h_residuals.push_back(TransferSquared(h.matrix, pixels1[i], pixels2[i]));
      }
      const double sigma = options.max_error_px / 2.0;  // the threshold is 2 sigma
      // COLMAP's test beside Torr's: a homography that explains most of F's
      // inliers marks a plane (or a turn), where F's extra inliers are the
      // false matches its degeneracy lets in (Chum et al. 2005, DEGENSAC).
      size_t f_count = 0, both = 0;
      for (size_t i = 0; i < pixels1.size(); ++i) {
        f_count += f.found && f.inliers[i] ? 1 : 0;
        both += f.found && f.inliers[i] && h.inliers[i] ? 1 : 0;
      }
      const bool planar =
          f_count > 0 &&
          static_cast<double>(both) >= options.planar_inlier_ratio * static_cast<double>(f_count);
      if (!f.found || planar || Gric(h_residuals, sigma, 2, 8) < Gric(f_residuals, sigma, 3, 7)) {
        inliers = h.inliers;
        result.model = "homography";
      }
    }
  }
  for (size_t i = 0; i < inliers.size(); ++i) {
    if (inliers[i]) result.inliers.push_back(matches[i]);
  }
  if (static_cast<int>(result.inliers.size()) < options.min_inliers) {
    result.reason = std::to_string(result.inliers.size()) + " of " +
                    std::to_string(matches.size()) + " matches fit one " + result.model +
                    " matrix, fewer than " + std::to_string(options.min_inliers);
  }
  return result;
}

}  // namespace bimodal
