// The geotag-outlier stage of `mapper build` (geotag_outliers.h).
#include "mapper/geotag_outliers.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "shared/util/log.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

// The offset (m, ENU) from a registered image's geotag prior to its camera
// centre; nullopt for an image unregistered or without a prior.
std::optional<Eigen::Vector3d> OffsetFromGeotag(const ReconstructionImage& image) {
  if (!image.registered || !image.prior_center) return std::nullopt;
  return CameraCenterInWorld(image.cam_from_world) - *image.prior_center;
}

}  // namespace

void MergeComponent(const Reconstruction& other, Reconstruction* target) {
  std::map<int64_t, int64_t> new_id;
  for (const auto& [id, point] : other.points) {
    const int64_t merged = target->next_point_id++;
    new_id[id] = merged;
    target->points[merged] = point;
  }
  for (size_t i = 0; i < other.images.size(); ++i) {
    const ReconstructionImage& image = other.images[i];
    if (!image.registered) continue;
    ReconstructionImage& into = target->images[i];
    into.registered = true;
    into.cam_from_world = image.cam_from_world;
    into.prior_center = image.prior_center;
    into.prior_sigma_horizontal_m = image.prior_sigma_horizontal_m;
    into.prior_sigma_vertical_m = image.prior_sigma_vertical_m;
    for (size_t k = 0; k < image.point_of_keypoint.size(); ++k) {
      const int64_t id = image.point_of_keypoint[k];
      into.point_of_keypoint[k] = id == kNoPoint ? kNoPoint : new_id.at(id);
    }
  }
}

std::optional<double> DistanceToGeotag(const ReconstructionImage& image) {
  const std::optional<Eigen::Vector3d> offset = OffsetFromGeotag(image);
  return offset ? std::optional<double>(offset->norm()) : std::nullopt;
}

std::optional<double> GeotagOutlierDistance(const ReconstructionImage& image) {
  const std::optional<Eigen::Vector3d> offset = OffsetFromGeotag(image);
  if (!offset) return std::nullopt;
  const double up_scale = image.prior_sigma_vertical_m > 0.0
                              ? image.prior_sigma_horizontal_m / image.prior_sigma_vertical_m
                              : 1.0;
  return std::hypot(offset->head<2>().norm(), up_scale * offset->z());
}

namespace {

// GeotagOutlierDistance of each image of `r` (nullopt: unregistered or
// without a geotag).
std::vector<std::optional<double>> OutlierDistances(const Reconstruction& r) {
  std::vector<std::optional<double>> distances;
  for (const ReconstructionImage& image : r.images) {
    distances.push_back(GeotagOutlierDistance(image));
  }
  return distances;
}

// The key frames of `run` of `r` (registered; the others not) with the
// points two or more of them see, without features (geo-registration needs
// only poses and points): a component of its own.
Reconstruction CutOut(const Reconstruction& r, const std::set<int>& run) {
  Reconstruction part;
  part.camera = r.camera;
  part.refine_camera = r.refine_camera;
  part.next_point_id = r.next_point_id;
  part.images.resize(r.images.size());
  for (size_t i = 0; i < r.images.size(); ++i) {
    const ReconstructionImage& image = r.images[i];
    ReconstructionImage& into = part.images[i];
    into.frame = image.frame;
    into.name = image.name;
    into.point_of_keypoint.assign(image.point_of_keypoint.size(), kNoPoint);
    if (run.count(static_cast<int>(i)) == 0) continue;
    into.registered = image.registered;
    into.cam_from_world = image.cam_from_world;
  }
  for (const auto& [id, point] : r.points) {
    ReconstructionPoint kept;
    kept.position = point.position;
    kept.mean_error_px = point.mean_error_px;
    for (const ImageObservation& observation : point.track) {
      if (run.count(observation.image) != 0) kept.track.push_back(observation);
    }
    if (kept.track.size() < 2) continue;
    for (const ImageObservation& observation : kept.track) {
      part.images[static_cast<size_t>(observation.image)]
          .point_of_keypoint[static_cast<size_t>(observation.keypoint)] = id;
    }
    part.points[id] = std::move(kept);
  }
  return part;
}

// The runs of geotag outliers of `r` (RejoinGeotagOutlierRuns), in image
// order: outliers, and the untagged key frames between two of them or
// between one and an end of the sequence (nothing there checks them).
std::vector<std::vector<int>> OutlierRuns(const Reconstruction& r, double max_error_m) {
  std::vector<std::vector<int>> runs;
  std::vector<int> current, untagged;
  bool inlier_before = false;  // a tagged inlier since the sequence began
  const std::vector<std::optional<double>> distances = OutlierDistances(r);
  for (size_t i = 0; i < r.images.size(); ++i) {
    if (!r.images[i].registered) continue;
    const std::optional<double>& off = distances[i];
    if (!off) {
      untagged.push_back(static_cast<int>(i));
      continue;
    }
    if (*off <= max_error_m) {
      if (!current.empty()) runs.push_back(current);
      current.clear();
      untagged.clear();
      inlier_before = true;
      continue;
    }
    if (!current.empty() || !inlier_before) {
      current.insert(current.end(), untagged.begin(), untagged.end());
    }
    untagged.clear();
    current.push_back(static_cast<int>(i));
  }
  current.insert(current.end(), untagged.begin(), untagged.end());
  if (!current.empty() && current.size() > untagged.size()) runs.push_back(current);
  return runs;
}

// Cuts `run` out of `r`, geo-registers it by its own geotags and merges it
// back where they place it; nullopt (and `r` as it was) when they do not.
std::optional<RejoinedRun> Rejoin(const std::vector<int>& run, int pass,
                                  const std::vector<std::optional<Geotag>>& geotags,
                                  const GeoRegisterOptions& options, Reconstruction* r) {
  const std::set<int> members(run.begin(), run.end());
  Reconstruction part = CutOut(*r, members);
  std::vector<std::optional<Geotag>> part_geotags(r->images.size());
  for (const int i : run) part_geotags[static_cast<size_t>(i)] = geotags[static_cast<size_t>(i)];
  const GeoRegisterResult placed = GeoRegister(&part, part_geotags, options);
  const std::string what = "key frames " + r->images[static_cast<size_t>(run.front())].name +
                           " to " + r->images[static_cast<size_t>(run.back())].name + " (" +
                           std::to_string(run.size()) + ")";
  if (!placed.success) {
    LogWarning() << what
                 << " left their geotags and their own do not place them: " << placed.reason;
    return std::nullopt;
  }
  for (const int i : run) r->DeregisterImage(i);
  MergeComponent(part, r);
  const std::string how =
      "cut out with " + what + ", which had left their geotags, and joined again by their own (" +
      std::to_string(placed.inliers) + " of " + std::to_string(placed.geotags) + " inliers, " +
      FormatShortest(placed.rms_error_m) + " m rms; pass " + std::to_string(pass) + ")";
  LogInfo() << how;
  return RejoinedRun{run.front(), run.back(), run, pass, placed.inliers, placed.rms_error_m, how};
}

}  // namespace

std::vector<RejoinedRun> RejoinGeotagOutlierRuns(const std::vector<std::optional<Geotag>>& geotags,
                                                 const GeoRegisterOptions& options,
                                                 Reconstruction* r) {
  std::vector<RejoinedRun> rejoined;
  // A run tried once, joined or not, is not tried again: its key frames
  // have not moved since, or moved as one, so its geotags would place it
  // where it is (and a second cut would split its points again).
  std::set<std::vector<int>> tried;
  for (int pass = 1; pass <= kRejoinPasses; ++pass) {
    bool joined = false;
    for (const std::vector<int>& run : OutlierRuns(*r, options.max_error_m)) {
      int tagged = 0;
      for (const int i : run) tagged += r->images[static_cast<size_t>(i)].prior_center ? 1 : 0;
      if (tagged < 2 * options.min_geotags || !tried.insert(run).second) continue;
      if (std::optional<RejoinedRun> done = Rejoin(run, pass, geotags, options, r)) {
        rejoined.push_back(std::move(*done));
        joined = true;
      }
    }
    if (!joined) break;
    if (pass == kRejoinPasses) {
      LogWarning() << "the rejoin of runs of geotag outliers stops after " << kRejoinPasses
                   << " passes, the last of which still joined runs";
    }
  }
  return rejoined;
}

void DropGeotagOutliers(double max_error_m, Reconstruction* r,
                        std::vector<ImageOutcome>* outcomes) {
  // Registered key frames with a geotag, in order, and whether each stays.
  const std::vector<std::optional<double>> distances = OutlierDistances(*r);
  std::vector<std::pair<int, bool>> tagged;
  for (size_t i = 0; i < r->images.size(); ++i) {
    if (distances[i]) tagged.emplace_back(static_cast<int>(i), *distances[i] <= max_error_m);
  }
  // An untagged key frame goes with its tagged neighbours (the nearest
  // before and after it): when every one of them leaves, so does it.
  std::vector<std::string> untagged_drops(r->images.size());
  for (size_t i = 0; i < r->images.size(); ++i) {
    if (!r->images[i].registered || r->images[i].prior_center) continue;
    const auto after =
        std::lower_bound(tagged.begin(), tagged.end(), std::make_pair(static_cast<int>(i), false));
    std::vector<std::pair<int, bool>> neighbours;
    if (after != tagged.begin()) neighbours.push_back(*std::prev(after));
    if (after != tagged.end()) neighbours.push_back(*after);
    if (neighbours.empty() ||
        std::any_of(neighbours.begin(), neighbours.end(), [](const auto& n) { return n.second; })) {
      continue;
    }
    std::string names;
    for (const auto& n : neighbours) {
      names += (names.empty() ? "" : " and ") + r->images[static_cast<size_t>(n.first)].name;
    }
    untagged_drops[i] =
        "it has no geotag, and its nearest key frames with one (" + names + ") leave the map";
  }
  for (size_t i = 0; i < r->images.size(); ++i) {
    if (!untagged_drops[i].empty()) {
      LogWarning() << "key frame " << r->images[i].name << " leaves the map: " << untagged_drops[i];
      r->DeregisterImage(static_cast<int>(i));
      (*outcomes)[i] = {-1, "dropped: " + untagged_drops[i]};
      continue;
    }
    const ReconstructionImage& image = r->images[i];
    const std::optional<double>& off = distances[i];
    if (!off || *off <= max_error_m) continue;
    const std::string figures = FormatShortest(*DistanceToGeotag(image)) + " m from its geotag (" +
                                FormatShortest(*off) + " m with its height weighed by the " +
                                "geotags' vertical sigma; inlier distance " +
                                FormatShortest(max_error_m) + " m)";
    LogWarning() << "key frame " << image.name << " leaves the map: its pose is " << figures;
    r->DeregisterImage(static_cast<int>(i));
    (*outcomes)[i] = {-1, "dropped: its pose is " + figures};
  }
}
}  // namespace bimodal
