// Geo-registration of a reconstruction (issue 6): a robust similarity from
// the registered cameras' centres to their geotags in a local ENU frame
// (shared/geodesy), then an up-vector prior for the tilt that GPS altitude
// noise leaves: the vertical levelled from the cameras themselves where their
// headings allow it, else the roll about a near-straight track, which the
// centres alone leave unobservable.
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
// direction of the track), and the tilt then comes from the up prior alone:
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
  // Up-vector prior: the cameras are held upright, so the similarity's tilt
  // (a few degrees on a street a few metres wide: GPS altitude is noisy) is
  // corrected from their orientations, in one of two ways; never when
  // up_prior is false.
  //
  // Levelling (OpenSfM's "no_roll" orientation prior): without roll, each
  // camera's x axis (image right) is horizontal, so the vertical is the
  // direction most orthogonal to all of them (the eigenvector of the
  // smallest eigenvalue of sum x x^T over the registered cameras), its sign
  // the one the cameras' mean down vector (+y) points against. The map is
  // rotated by the smallest rotation taking that vertical to +z, and the
  // heading, scale and translation are then refitted to the inlier geotags
  // with the vertical held: a least-squares similarity of the horizontal
  // positions (heading, scale, east and north) and the mean height offset,
  // as OpenSfM does. This needs x axes that span a plane (headings that
  // change: turns, a U-turn with its turn): applied when the second
  // eigenvalue of the mean of x x^T (the x axes' mean squared sine off their
  // main direction) is at least level_min_spread, and the cameras are
  // upright (the RMS angle of the x axes off the fitted horizontal, from the
  // smallest eigenvalue, at most level_max_roll_deg and the smallest
  // eigenvalue at most a quarter of the second); never when
  // level_from_cameras is false.
  //
  // Roll about the track (the fallback, for one heading): the rotation
  // about the track's principal axis is chosen to make the mean camera down
  // vector point as close to -z as it can. Applied when levelling is not
  // and the track is near-straight (the second singular value of the
  // inliers' centred ENU centres below straight_ratio of the first) or
  // always with force_up_prior. The rotation is about the track's principal
  // axis through the centres' centroid, so the centres of a straight track
  // stay put. Skipped when the registered cameras' down vectors do not agree
  // (their mean shorter than 0.3) or the axis is vertical.
  bool up_prior = true;
  bool level_from_cameras = true;
  double level_min_spread = 0.05;
  double level_max_roll_deg = 8.0;
  double straight_ratio = 0.1;
  bool force_up_prior = false;
  // Sigmas for geotags whose accuracy is unknown (0), and the vertical
  // sigma as a multiple of the horizontal (GPS is worse vertically).
  double default_accuracy_m = 10.0;
  double vertical_factor = 1.5;
  void Check() const;
};

// Which up-vector prior set the final vertical (see GeoRegisterOptions).
enum class UpPriorMethod {
  kNone,              // the similarity's own
  kLevelFromCameras,  // levelled from the cameras' x axes, heading refitted
  kRollAboutTrack,    // rotated about the straight track's axis
};

// "none", "level_from_cameras", "roll_about_track" (for reports).
const char* UpPriorMethodName(UpPriorMethod method);

struct GeoRegisterResult {
  bool success = false;
  std::string reason;  // why not (too few geotags, no consensus, ...)
  Geodetic origin;
  Sim3d enu_from_world;  // applied to the reconstruction on success
  int geotags = 0;       // registered images with a geotag
  int inliers = 0;
  UpPriorMethod up_prior_method = UpPriorMethod::kNone;
  bool up_prior_applied() const { return up_prior_method != UpPriorMethod::kNone; }
  // The angle (degrees) between the map's up direction under the similarity
  // alone and under the applied prior: the tilt it corrected.
  double tilt_correction_deg = 0.0;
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
