// `mapper align` (issue 6): moves a map onto a reference model, like
// COLMAP's model_aligner. The robust similarity (RANSAC over Umeyama,
// shared/estimators/sim3_ransac.h) from the map's key-frame centres to the
// centres of the reference's images of the same name is applied to every
// key-frame pose and landmark. The aligned map is in the reference's frame:
// geo-registered about `origin` when the reference is ENU metres about it,
// else without an origin (the map's own one no longer applies). Each key
// frame's distance to its reference image becomes its registration_error
// (none for a key frame without one), and their RMS the map's
// registration_rms.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "shared/geodesy/geodesy.h"
#include "shared/geometry/rigid3.h"
#include "shared/map/map.h"

namespace bimodal {

struct AlignOptions {
  double max_error = 1.0;  // RANSAC inlier distance, in the reference's units
  int min_common_images = 3;
  std::optional<Geodetic> origin;  // the reference is ENU about this point
  uint64_t seed = 1;
  void Check() const;
};

struct AlignResult {
  Sim3d reference_from_map;
  int common_images = 0;
  int inliers = 0;
  double rms_error = 0.0;  // over the inliers, reference units
  // Over every common image, inliers or not: the map's registration_rms
  // (each key frame's own residual is its KeyFrame::registration_error).
  double registration_rms = 0.0;
  std::vector<std::string> names;           // common images, in map order
  std::vector<double> residuals;            // per common image, after alignment
  std::vector<double> rotation_errors_deg;  // per common image, after alignment
};

// Aligns `map` in place. Throws InputError naming `reference_name` when too
// few images are in common or no similarity fits (saying so when the common
// camera centres are collinear: the roll about that line is unobservable).
AlignResult AlignMap(const Map& reference, const std::string& reference_name,
                     const AlignOptions& options, Map* map);

}  // namespace bimodal
