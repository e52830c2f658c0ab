// Absolute pose of a calibrated camera from 2D-3D correspondences: RANSAC over
// P3P minimal samples, non-linear refinement on the inliers, and the pose's
// covariance.
//
// Conventions:
//   * cam_from_world maps world points into the camera frame (rigid3.h);
//     the camera looks along +z (camera.h).
//   * The residual is the reprojection error in pixels through
//     Camera::Project (distortion included); a point at or behind the camera
//     plane is an outlier. For the bearing overload it is
//     f * sin(angle between bearing and point), the pixel error of a pinhole
//     camera of focal length f near its centre.
//   * Covariance: the 6-vector [omega; delta_t] perturbs the pose as
//       cam_from_world = {Exp(omega) * R, t + delta_t},
//     omega a rotation vector in the camera frame (radians), t the
//     cam_from_world translation (metres, world units). The camera centre
//     C = -R^T t in the world frame gets J * covariance_6x6 * J^T with
//     J = [-R^T [t]_x, -R^T] (first order).
//   * Residual variance: sigma^2 = sum of squared inlier residuals / (2n - 6)
//     at the optimum, unless AbsolutePoseOptions::pixel_sigma_px gives sigma.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/camera/camera.h"
#include "shared/estimators/ransac.h"
#include "shared/geometry/rigid3.h"

namespace bimodal {

enum class P3PMethod {
  kLambdaTwist,  // Persson and Nordberg 2018 (default)
  kGrunert,      // Grunert 1841 / Haralick et al. 1994, the paper's quartic
};

enum class RobustLoss { kHuber, kCauchy };

struct AbsolutePoseOptions {
  // max_error in pixels (default 4 px); confidence, trials, LO and PROSAC as
  // in ransac.h. The fourth point of each sample picks one of the P3P
  // solutions and rejects the sample unless it reprojects within max_error.
  RansacOptions ransac;
  P3PMethod p3p = P3PMethod::kLambdaTwist;
  // Fewer inliers than this is "no consensus". At least 4.
  int min_num_inliers = 6;
  // Non-linear refinement of the RANSAC pose on its inliers (Ceres,
  // Levenberg-Marquardt on the quaternion manifold, camera fixed) with a
  // robust loss of this scale (pixels): Huber's (convex; the inliers are
  // within max_error already) or Cauchy's (redescending, for a generous
  // max_error). The inliers are re-selected after each refinement, which is
  // repeated while they change.
  bool refine = true;
  RobustLoss refine_loss = RobustLoss::kHuber;
  double refine_loss_scale_px = 2.0;
  int refine_max_iterations = 50;
  // Covariance of the final pose from the Jacobian at the optimum.
  bool estimate_covariance = true;
  // Pixel noise sigma for the covariance; 0 estimates it from the inliers.
  double pixel_sigma_px = 0.0;

  // Throws ConfigError naming the field unless every value is in range.
  void Check() const;
};

struct AbsolutePoseResult {
  bool success = false;
  std::string reason;  // why not, when !success (too few points, no consensus, ...)
  Rigid3d cam_from_world;
  std::vector<char> inlier_mask;  // per correspondence, 1 for an inlier of the final pose
  size_t num_inliers = 0;
  int num_trials = 0;  // RANSAC's minimal samples
  // Wall time of the two stages (reports only; never compared in tests).
  double ransac_seconds = 0.0;
  double refinement_seconds = 0.0;  // refinement, inlier re-selection and covariance
  double rms_error_px = std::numeric_limits<double>::quiet_NaN();  // over the inliers
  double sigma_px = std::numeric_limits<double>::quiet_NaN();      // used for the covariance
  // [omega; delta_t] (see the conventions above); NaN unless has_covariance.
  bool has_covariance = false;
  Eigen::Matrix<double, 6, 6> covariance_6x6 =
      Eigen::Matrix<double, 6, 6>::Constant(std::numeric_limits<double>::quiet_NaN());
  // Of the camera centre in the world frame (metres^2).
  Eigen::Matrix3d center_covariance_in_world =
      Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// Pixels (distorted, as observed) of `camera` and their world points.
// Throws std::invalid_argument when the sizes differ, ConfigError on bad
// options; an expected failure is an unsuccessful result with a reason.
AbsolutePoseResult EstimateAbsolutePose(const Camera& camera,
                                        const std::vector<Eigen::Vector2d>& pixels,
                                        const std::vector<Eigen::Vector3d>& points_in_world,
                                        const AbsolutePoseOptions& options);

// Bearings in the camera frame (normalised here); `focal_length_px` only scales the error
// to pixels (max_error, loss scale and sigma stay in pixels).
AbsolutePoseResult EstimateAbsolutePose(const std::vector<Eigen::Vector3d>& bearings_in_cam,
                                        const std::vector<Eigen::Vector3d>& points_in_world,
                                        double focal_length_px, const AbsolutePoseOptions& options);

// Priors of a camera whose intrinsics are not calibrated (a phone's EXIF
// focal length, a field-of-view default, another camera's), for
// RefinePoseAndIntrinsics: Gaussian about the camera's own values.
struct IntrinsicsPrior {
  double focal_sigma = 0.02;  // relative, of fx and fy (refined by one factor); 0 holds them
  double k1_sigma = 0.1;      // of OpenCV's k1 (normalized units)
  int max_rounds = 3;         // refinements while the re-selected inliers change

  void Check() const;  // ConfigError naming the field
};

struct RefinedIntrinsics {
  bool refined = false;      // false: the pose and the camera are as they were
  Camera camera;             // with the refined fx, fy and k1 (4 coefficients at least)
  double focal_scale = 1.0;  // refined fx / the prior's
  // Posterior sigmas (the prior's where the inliers say nothing).
  double focal_sigma = std::numeric_limits<double>::quiet_NaN();  // relative
  double k1_sigma = std::numeric_limits<double>::quiet_NaN();
};

// Self-calibration of a single shot: refines result->cam_from_world together
// with one factor on fx and fy and k1 of `camera` (its other coefficients
// held), on result's inliers, with the robust loss of `options` and the
// priors as two more residuals; the inliers are re-selected with the refined
// camera (options.ransac.max_error) and the refinement repeated while they
// change. The covariance is of all 8 parameters from the Jacobian at the
// optimum (pixel sigma re-estimated from the inliers over 2n - 8 degrees of
// freedom, 2n - 7 with the focal length held, or options.pixel_sigma_px), and result's 6x6 and
// centre covariances become its pose block: the marginal over the intrinsics, so that the focal
// length's trade with depth widens the pose where the data cannot tell them apart. An uncalibrated
// camera's error otherwise goes into the pose unseen: with the barrel distortion of k1 = -0.05
// taken for a pinhole, 22 of the sample scene's 25 placed shots sat behind their true centre along
// the optical axis, by up to 0.29 m at 4 to 32 m. The priors are weighed against the pixel sigma of
// the inliers, re-estimated after each round (another round while it changes by more than 10%), or
// options.pixel_sigma_px. Leaves `result` untouched (refined = false) when it is not a success, has
// or keeps fewer than max(8, options.min_num_inliers) inliers, or the solve or its covariance
// fails.
RefinedIntrinsics RefinePoseAndIntrinsics(const Camera& camera,
                                          const std::vector<Eigen::Vector2d>& pixels,
                                          const std::vector<Eigen::Vector3d>& points_in_world,
                                          const IntrinsicsPrior& prior,
                                          const AbsolutePoseOptions& options,
                                          AbsolutePoseResult* result);

// The camera centre's covariance in the world frame from the pose's
// (conventions above).
Eigen::Matrix3d CenterCovarianceInWorld(const Rigid3d& cam_from_world,
                                        const Eigen::Matrix<double, 6, 6>& covariance_6x6);

}  // namespace bimodal
