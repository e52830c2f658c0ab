// The geotag-outlier stage of `mapper build` (build.h), after the
// components are geo-registered: runs of key frames the map carried away
// from their geotags join it again by their own, and the key frames still
// off leave it. Also the merge of one component into another, which both
// this stage and the joining of components by their geotags use.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mapper/geo_register.h"
#include "mapper/incremental_sfm.h"
#include "mapper/reconstruction.h"
#include "shared/map/map.h"

namespace bimodal {

// A run of key frames cut from the map where it left their geotags and
// joined again by them (RejoinGeotagOutlierRuns).
struct RejoinedRun {
  int first_key_frame = 0, last_key_frame = 0;  // image indices, inclusive
  std::vector<int> key_frames;                  // registered in the run (image indices)
  int pass = 1;                                 // of RejoinGeotagOutlierRuns that joined it
  int inliers = 0;                              // of its geotags, in the similarity's RANSAC
  double rms_error_m = 0.0;                     // over them
  std::string description;  // for the log and its key frames' outcomes in the report
};

// Moves the registered images and points of `other` (a component over the
// same images, none registered in both) into `target`, with new point ids.
void MergeComponent(const Reconstruction& other, Reconstruction* target);

// How far a registered image's camera centre is from its geotag prior, in
// metres (3D): the geotag residual the report and the map record. nullopt
// for an image unregistered or without a prior.
std::optional<double> DistanceToGeotag(const ReconstructionImage& image);

// How far a registered image's camera centre is from its geotag prior, in
// horizontal metres: the vertical part is scaled by the prior's horizontal
// over its vertical sigma, as the adjustment with priors weighs it (GPS
// height is the noisier: vertical_factor 1.5). nullopt for an image
// unregistered or without a prior.
std::optional<double> GeotagOutlierDistance(const ReconstructionImage& image);

// The most passes of RejoinGeotagOutlierRuns. The whole city (818 key
// frames, 6.9 km of drive; tools/results, its map built by fe9d200): 24
// runs joined in 4 passes (7, 11, 5, 1), and 767 key frames stayed, 171
// within 2 m of the truth and 4.7 m rms from it over all; with one pass
// (85374ee) 7 runs, 437 key frames, 127 within 2 m, 11.3 m rms.
inline constexpr int kRejoinPasses = 5;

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
// register it is left as it was, for DropGeotagOutliers. One similarity fits
// only part of a run that drifts, or of two pieces that left the map at two
// weak links: so the runs are found and joined again in passes, until a pass
// joins none or kRejoinPasses have run; a run tried once is not tried again.
// Returns the runs joined again, pass by pass, each pass's in image order; a
// later pass's run lies within an earlier one, so runs can overlap.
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
