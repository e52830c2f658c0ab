// `mapper build` (issue 6): the whole offline pipeline, from a reference
// video or image folder to the map the localizer matches shots against.
//
//   front end (front_end.h: features, the paper's key frames, verified
//   matches) -> incremental SfM over the key frames (incremental_sfm.h) ->
//   geo-registration with an up-vector prior and a bundle adjustment with
//   geotag priors (geo_register.h) -> every other frame registered against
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

// A run of key frames cut from the map where it left their geotags and
// joined again by them (RejoinGeotagOutlierRuns).
struct RejoinedRun {
  int first_key_frame = 0, last_key_frame = 0;  // image indices, inclusive
  std::vector<int> key_frames;                  // registered in the run (image indices)
  int inliers = 0;                              // of its geotags, in the similarity's RANSAC
  double rms_error_m = 0.0;                     // over them
  std::string description;  // for the log and its key frames' outcomes in the report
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

// How far a registered image's camera centre is from its geotag prior, in
// horizontal metres: the vertical part is scaled by the prior's horizontal
// over its vertical sigma, as the adjustment with priors weighs it (GPS
// height is the noisier: vertical_factor 1.5). nullopt for an image
// unregistered or without a prior.
std::optional<double> GeotagOutlierDistance(const ReconstructionImage& image);

// A map that folds at a weak link, or drifts along a street, carries whole
// runs of key frames away from their geotags. Each run of consecutive
// outliers (registered key frames farther than the options' max_error_m,
// GeotagOutlierDistance, from their geotags; no inlier between two of them,
// and key frames without a geotag between two outliers, or between one and
// the end of the sequence, go with them) with
// at least twice min_geotags geotags (a similarity's 7 degrees of freedom
// fit almost any three poses to three geotags) is cut from the map with the
// points two or more of its key frames see, geo-registered by its own
// geotags (`options`, whose origin is the map's), and joins the map again
// where they place it, as a component of its own would. `r` is in ENU
// already and `geotags` is per image. A run whose own geotags do not
// register it is left as it was, for DropGeotagOutliers. Returns the runs
// joined again, in image order.
std::vector<RejoinedRun> RejoinGeotagOutlierRuns(const std::vector<std::optional<Geotag>>& geotags,
                                                 const GeoRegisterOptions& options,
                                                 Reconstruction* r);

// Key frames farther than `max_error_m` (GeotagOutlierDistance) from their
// geotags leave the map, with the reason in `outcomes`: either the pose is
// wrong (a false registration would mislead every shot matched to it) or
// the geotag is, and the key frames around it cover its view. A key frame
// without a geotag goes with its nearest geotagged key frames before and
// after it: when all of them leave, it does too, since nothing else checks
// its pose.
void DropGeotagOutliers(double max_error_m, Reconstruction* r, std::vector<ImageOutcome>* outcomes);

}  // namespace bimodal
