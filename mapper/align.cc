#include "mapper/align.h"

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mapper/build_info.h"
#include "shared/estimators/sim3_ransac.h"
#include "shared/geometry/sim3.h"
#include "shared/util/error.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

// Why no similarity fits, for a failed fit: the plain statement when the
// common centres lie on a straight line in the map or the reference (every
// RANSAC sample is then degenerate), else the fit's own reason.
std::string FailureReason(const std::vector<Eigen::Vector3d>& in_map,
                          const std::vector<Eigen::Vector3d>& in_reference,
                          const std::string& fit_reason) {
  const bool map_line = !SpreadOffLine(ComputePrincipalAxes(in_map), kCollinearSpreadRatio);
  const bool reference_line =
      !SpreadOffLine(ComputePrincipalAxes(in_reference), kCollinearSpreadRatio);
  if (!map_line && !reference_line) return "no similarity aligns the map to it: " + fit_reason;
  const char* where = map_line && reference_line ? "map and the reference"
                      : map_line                 ? "map"
                                                 : "reference";
  return "the " + std::to_string(in_map.size()) + " common camera centres are collinear in the " +
         where +
         " (a straight track): the rotation about the track is not observable; give a "
         "reference with a turn or use geotags";
}

}  // namespace

void AlignOptions::Check() const {
  CheckOption(max_error > 0 && std::isfinite(max_error), "align: max_error must be > 0");
  CheckOption(min_common_images >= 3, "align: min_common_images must be >= 3");
}

AlignResult AlignMap(const Map& reference, const std::string& reference_name,
                     const AlignOptions& options, Map* map) {
  options.Check();
  std::map<std::string, Eigen::Vector3d> reference_centers;
  for (const KeyFrame& frame : reference.key_frames) {
    reference_centers[frame.name] = CameraCenterInWorld(frame.cam_from_map);
  }
  AlignResult result;
  std::vector<Eigen::Vector3d> from, to;
  for (const KeyFrame& frame : map->key_frames) {
    const auto it = reference_centers.find(frame.name);
    if (it == reference_centers.end()) continue;
    from.push_back(CameraCenterInWorld(frame.cam_from_map));
    to.push_back(it->second);
    result.names.push_back(frame.name);
  }
  std::map<std::string, Eigen::Quaterniond> rotation_of;
  for (const KeyFrame& frame : reference.key_frames)
    rotation_of[frame.name] = frame.cam_from_map.rotation;
  result.common_images = static_cast<int>(from.size());
  if (result.common_images < options.min_common_images) {
    throw InputError(reference_name, 0, "images",
                     std::to_string(result.common_images) + " of the map's " +
                         std::to_string(map->key_frames.size()) +
                         " key frames are in the reference; " +
                         std::to_string(options.min_common_images) + " needed");
  }
  Sim3RansacOptions ransac;
  ransac.ransac.max_error = options.max_error;
  ransac.ransac.seed = options.seed;
  ransac.min_num_inliers = options.min_common_images;
  const Sim3RansacResult fit = EstimateSim3Robust(from, to, ransac);
  if (!fit.success) {
    throw InputError(reference_name, 0, "images", FailureReason(from, to, fit.reason));
  }
  result.reference_from_map = fit.b_from_a;
  result.inliers = static_cast<int>(fit.num_inliers);
  result.rms_error = fit.rms_error;
  for (size_t i = 0; i < from.size(); ++i) {
    result.residuals.push_back((fit.b_from_a * from[i] - to[i]).norm());
  }
  // Every key frame's distance to the reference, inlier or not: where the
  // map is off the reference, a position found there inherits it.
  std::map<std::string, double> error_of;
  for (size_t i = 0; i < from.size(); ++i) error_of[result.names[i]] = result.residuals[i];
  for (KeyFrame& frame : map->key_frames) {
    frame.cam_from_map = fit.b_from_a.TransformPose(frame.cam_from_map);
    const auto error = error_of.find(frame.name);
    frame.registration_error =
        error == error_of.end() ? std::nullopt : std::optional<double>(error->second);
    const auto it = rotation_of.find(frame.name);
    if (it != rotation_of.end()) {
      result.rotation_errors_deg.push_back(frame.cam_from_map.rotation.angularDistance(it->second) *
                                           180.0 / M_PI);
    }
  }
  for (Landmark& landmark : map->landmarks) {
    landmark.position_in_map = fit.b_from_a * landmark.position_in_map;
  }
  map->origin = options.origin;
  // Over every common key frame, as `mapper build` over every geotag (the
  // fit's own rms_error leaves out the outliers).
  result.registration_rms = RecordRegistrationRms(result.residuals, &map->build);
  return result;
}

}  // namespace bimodal
