// `mapper build` (issue 6): the whole offline pipeline, from a reference
// video or image folder to the map the localizer matches shots against.
//
//   front end (front_end.h: features, the paper's key frames, verified
//   matches) -> incremental SfM over the key frames (incremental_sfm.h) ->
//   geo-registration with an up-vector prior (geo_register.h) -> runs of
//   key frames carried away from their geotags joined again by them, and
//   the key frames still off dropped (geotag_outliers.h) -> a bundle
//   adjustment with geotag priors -> every other frame registered against
//   the map (P3P RANSAC on its matches to the key frames around it) ->
//   the map (shared/map/map.h) and a JSON build report.
//
// The map holds the largest component and, when it is geo-registered,
// every other component its own geotags place in the
// same ENU frame (their relative placement is then as good as the GPS, not
// the reconstruction). Frames that are not key frames keep
// their poses in the report only (the map's key frames are what retrieval
// searches). Landmark colours are sampled from the first key frame that
// sees them; a landmark's descriptor is its track's medoid (the
// observation with the least summed distance to the others).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mapper/front_end.h"
#include "mapper/geo_register.h"
#include "mapper/geotag_outliers.h"
#include "mapper/incremental_sfm.h"
#include "shared/map/map.h"

namespace bimodal {

struct BuildOptions {
  FrontEndOptions front_end;
  IncrementalSfmOptions sfm;
  GeoRegisterOptions geo;
  // Register every non-key frame against the map after the reconstruction.
  bool register_frames = true;
  AbsolutePoseOptions frame_pose;
  int min_frame_inliers = 20;
  void Check() const;
};

struct FramePose {
  int frame = 0;
  std::string name;
  bool key_frame = false;
  bool registered = false;
  Rigid3d cam_from_map;
  int inliers = 0;
  std::string reason;  // how it was posed, or why not
};

struct BuildResult {
  Map map;
  FrontEndResult front_end;  // key-frame features moved into the map
  std::vector<SfmComponentReport> components;
  std::vector<int> merged_components;      // besides the largest, placed in the map by geotags
  std::vector<RejoinedRun> rejoined_runs;  // cut where they left their geotags, joined again
  std::vector<ImageOutcome> key_frame_outcomes;  // per key frame
  std::optional<GeoRegisterResult> geo;          // when there were geotags
  std::optional<BundleAdjustmentSummary> geo_adjustment;
  std::vector<double> final_geo_residuals_m;  // after the adjustment with priors
  std::vector<FramePose> frames;              // every input frame
  double seconds_front_end = 0, seconds_sfm = 0, seconds_geo = 0, seconds_frames = 0;
};

// Throws IoError / InputError naming the input, ConfigError for options,
// InputError naming the input (exit 3) when nothing could be reconstructed,
// with the reason.
BuildResult RunBuild(const BuildOptions& options);

// The build report: inputs, counts per stage, components, geo residuals,
// per-frame poses or reasons, timings.
std::string BuildReportJson(const BuildResult& result);

}  // namespace bimodal
