// Geo-registration of a reconstruction (issue 6): a robust similarity from
// the registered cameras' centres to their geotags in a local ENU frame
// (shared/geodesy), with an up-vector prior for the roll about a
// near-straight track, which the centres alone leave unobservable.
//
// The ENU origin is the first geotag's position (in image order, registered
// image or not; altitude included) unless the options give one. After
// GeoRegister the reconstruction's world frame is that ENU frame (x east,
// y north, z up, metres): registered poses and all points are transformed,
// and each image with a geotag, registered or not, gets its prior (the
// geotag's ENU position, sigmas from its accuracy) for a final bundle
// adjustment; priors of images without one are cleared (they were in the
// old frame).
//
// Centres that are collinear to rounding (Umeyama's rotation is undefined
// there) are fitted by a robust straight-line model instead (scale and
// direction of the track), and the roll then comes from the up prior alone:
// registration fails when the prior is off or cannot fix it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mapper/reconstruction.h"
#include "shared/geodesy/geodesy.h"
#include "shared/geometry/rigid3.h"
#include "shared/map/map.h"  // Geotag

namespace bimodal {

struct GeoRegisterOptions {
  std::optional<Geodetic> origin;  // else the first geotag
  // RANSAC inlier distance in metres (geotag noise is metres); the Sim3 is
  // refitted on the inliers.
  double max_error_m = 10.0;
  int min_geotags = 3;  // registered images with a geotag needed, and RANSAC inliers
  // Up-vector prior: the cameras are held roughly upright (their image
  // "down" axis, +y in the camera frame, points down in ENU), so the
  // rotation about the track's principal axis is chosen to make the mean
  // camera down vector point as close to -z as it can. Applied when the
  // track is near-straight (the second singular value of the inliers'
  // centred ENU centres below straight_ratio of the first) or always with
  // force_up_prior; never when up_prior is false. The rotation is about the
  // track's principal axis through the centres' centroid, so the centres of
  // a straight track stay put. Skipped when the registered cameras' down vectors do not
  // agree (their mean shorter than 0.3) or the axis is vertical.
  bool up_prior = true;
  double straight_ratio = 0.1;
  bool force_up_prior = false;
  // Sigmas for geotags whose accuracy is unknown (0), and the vertical
  // sigma as a multiple of the horizontal (GPS is worse vertically).
  double default_accuracy_m = 10.0;
  double vertical_factor = 1.5;
  void Check() const;
};

struct GeoRegisterResult {
  bool success = false;
  std::string reason;  // why not (too few geotags, no consensus, ...)
  Geodetic origin;
  Sim3d enu_from_world;  // applied to the reconstruction on success
  int geotags = 0;       // registered images with a geotag
  int inliers = 0;
  bool up_prior_applied = false;
  double rms_error_m = 0.0;  // 3D, over the RANSAC inliers, after the final Sim3 (and prior)
  // |enu_from_world * centre - geotag| (m) per registered geotagged image, in image order.
  std::vector<double> residuals_m;
};

// `geotags[i]` for reconstruction image i (same size as images). On success
// the reconstruction is moved into ENU and the priors are set; on failure
// (too few geotags, no consensus, an unobservable roll) it is unchanged and
// the reason gives the figures. Deterministic (RANSAC has a fixed seed).
// Throws ConfigError on bad options, std::invalid_argument when the sizes
// differ, InputError for a geotag outside WGS84's ranges.
GeoRegisterResult GeoRegister(Reconstruction* reconstruction,
                              const std::vector<std::optional<Geotag>>& geotags,
                              const GeoRegisterOptions& options);

}  // namespace bimodal
