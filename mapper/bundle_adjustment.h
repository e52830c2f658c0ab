// Bundle adjustment of a reconstruction with Ceres (issue 6): camera poses,
// 3D points and, when the camera is uncalibrated, its intrinsics, minimising
// robustified reprojection errors in pixels through the full camera model
// (shared/camera/camera.h, distortion included), plus optional camera-centre
// priors (geotags after geo-registration), as COLMAP 3.11 and OpenSfM do.
//
// Upright prior (with the centre priors only, when the world is ENU): the
// cameras are held without roll, so each variable image's x axis (image
// right) in the world should be horizontal; the residual is its z component
// (the sine of its angle off the horizontal) over sin(upright_sigma_deg).
// This is OpenSfM's "no roll" assumption as a soft term: it holds the
// vertical that geo-registration levelled while the priors pull on the
// centres, whose altitudes (GPS) would otherwise tilt the map by degrees on a
// narrow track.
//
// Gauge: without priors the first variable image's pose is held fixed and so
// is the distance from it to the second variable image's centre (scale); with
// priors on at least three images the priors fix translation, scale and
// heading, and the tilt too unless their centres lie near one line: the roll
// about that line is then held by the upright prior where the cameras' x
// axes cross the line (with one heading together with the line's slope from
// the priors: a slope error e becomes a roll of e cot(angle of the x axes to
// the line)), and otherwise by holding the first variable image's rotation
// (its centre stays free). Local adjustment: only `variable_images`
// and the points they observe move; every other registered image observing
// those points is held fixed. Two such fixed images fix the gauge by
// themselves; a single one fixes all but the scale about its centre, which
// is then held by the distance from it to the first variable image (unless a
// variable image has a prior).
//
// Parameterisation: each pose as its rotation (cam_from_world, on
// ceres::EigenQuaternionManifold) and its centre in a world shifted to the
// anchor image's centre (the held one); the scale is held exactly by keeping
// the scale image's centre on the sphere about the anchor through its start
// (ceres::SphereManifold), so no soft constraint competes with the data. "First"
// and "second" are by image index; the second is the next variable image whose
// centre differs from the first's. The focal length is one parameter, fx, with
// fy = fx * (fy / fx at the start).
//
// Observations whose point starts behind (or on) the camera plane are left
// out, and so are points left with fewer than two observations. Single
// threaded by default: the same input gives the same output, bit for bit.
#pragma once

#include <string>
#include <vector>

#include "mapper/reconstruction.h"
#include "shared/estimators/absolute_pose.h"  // RobustLoss

namespace bimodal {

struct BundleAdjustmentOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale_px = 1.0;
  // Refine the shared camera's intrinsics (only where the reconstruction
  // says refine_camera): focal length (fx and fy together, one parameter),
  // principal point, distortion (the coefficients the camera has; k1, k2
  // when it has none).
  bool refine_focal = true;
  bool refine_principal_point = false;
  bool refine_distortion = true;
  // Camera-centre priors of the images that have one, weighted by their
  // sigmas (ReconstructionImage::prior_*), with a Huber loss of this many
  // sigmas so that a wrong geotag cannot pull the map.
  bool use_priors = false;
  double prior_loss_sigmas = 3.0;
  // The upright prior's sigma (degrees of roll; the same Huber loss in
  // sigmas), on every variable image when use_priors is on; 0: off. Against
  // GPS altitudes it must be tight: on the simulated street of 16 key frames
  // (a U-turn, true roll 0) 5 degrees left the map tilted by 1.0 degree, 2 by
  // 0.3 and 1 by 0.2; hand-held phones roll a few degrees.
  double upright_sigma_deg = 2.0;
  int max_iterations = 100;
  double function_tolerance = 1e-6;
  int num_threads = 1;  // Ceres' multi-threaded solvers are not deterministic
  void Check() const;   // throws ConfigError naming the field
};

struct BundleAdjustmentSummary {
  bool success = false;
  std::string message;  // Ceres' termination message
  int iterations = 0;
  int residuals = 0;           // reprojection residual blocks
  int upright_residuals = 0;   // upright prior residual blocks
  bool rotation_held = false;  // a rotation held for the roll about collinear priors
  double initial_rms_px = 0.0, final_rms_px = 0.0;  // unrobustified, over observations
};

// `variable_images` empty: every registered image (global adjustment).
// Afterwards each adjusted point's mean_error_px is updated (the mean over its
// registered images; infinity when one sees it behind). Poses, points and
// intrinsics are written back only when the summary says success. Throws
// ConfigError on bad options, std::invalid_argument when a variable image is
// not a registered image or a used prior is not finite or has a sigma <= 0.
BundleAdjustmentSummary BundleAdjust(Reconstruction* reconstruction,
                                     const std::vector<int>& variable_images,
                                     const BundleAdjustmentOptions& options);

}  // namespace bimodal
