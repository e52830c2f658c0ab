// The mapper's front end (issue 5): frames -> grid SIFT and retrieval
// signatures -> the paper's key frames (shared points = verified matches)
// -> matches between key frames, sequential neighbours and loop candidates
// found by signature, each geometrically verified. Ready for reconstruction.
//
// Memory: the frames stream. Each frame's features (about 0.15 MB at
// 320 x 240, 0.5 MB per 4096 features, 1 MB at the cap of 8192) are read
// as the key-frame rule asks and released once it cannot ask again. Held are the key frames'
// and those of the frames from the last key frame to the furthest looked at:
// the search goes on while frames pass and ends `patience` failures after
// the last that passed, so a camera that barely moves widens the window (on
// a 10,000-frame video at 30 fps, at most 130 frames beside 228 key frames).
// With patience 0 the rule looks to the end of the sequence, and the whole
// of it is held. No image is kept; the result keeps the key frames' only.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mapper/key_frames.h"
#include "mapper/verify.h"
#include "shared/camera/exif.h"
#include "shared/features/grid_sift.h"
#include "shared/features/matching.h"
#include "shared/features/signature.h"
#include "shared/map/map.h"

namespace bimodal {

struct FrontEndOptions {
  std::string input;                                  // video file or image folder
  int64_t max_image_pixels = kDefaultMaxImagePixels;  // frames larger are refused (FrameSource)
  // Intrinsics: this file; else the first image's EXIF (focal length); else
  // a 60-degree field-of-view default, flagged, with uncalibrated
  // (fundamental / homography) verification.
  std::string intrinsics_path;
  // Geotags: this CSV (by image, frame or video time, interpolated between
  // tags); else, for an image folder, each image's EXIF GPS.
  std::string geotags_path;
  // At most 8192 features per frame, COLMAP's default: a map is built once,
  // and on large frames more of them give better poses (fountain-P11's
  // 6-megapixel images: 2.36 mm median centre error, against 2.51 mm at the
  // shared default of 4096). Frames of 640 x 480 have fewer anyway. The map
  // records the cap, and the localizer extracts its shots with it.
  GridSiftOptions features = [] {
    GridSiftOptions defaults;
    defaults.max_features = 8192;
    return defaults;
  }();
  SignatureOptions signature;
  MatchOptions matching;
  VerifyOptions verify;
  KeyFrameOptions key_frames;
  int sequential_neighbours = 2;  // key frame k is matched with k + 1 .. k + this
  int loop_candidates = 3;        // and with this many others nearest by signature
  // Loop candidates of two geotagged key frames must lie within this many
  // metres of each other (horizontally), plus three times their geotags'
  // combined 1-sigma accuracy; 0 turns the gate off. Repeated facades look
  // alike across a city, and a loop closed between two of them folds the map
  // (the whole city preset's facades are cut from 16 photographs: without the
  // gate, mapper match linked 49 loop pairs 200-421 m apart). 100 m is
  // COLMAP's spatial matcher's default reach; a key frame without a geotag
  // is not gated, and a geotag without an accuracy counts as 10 m.
  double loop_radius_m = 100.0;
  void Check() const;
};

struct KeyFramePair {
  int key1 = 0, key2 = 0;  // indices into key_frames, key1 < key2
  std::string kind;        // "sequential" or "loop"
  int signature_distance = 0;
  int matches = 0;  // after ratio test and mutual check
  int inliers = 0;  // verified
  std::string model;
  std::string reason;                        // why not linked; empty when linked
  std::vector<FeatureMatch> inlier_matches;  // keypoints of key1 and key2 (not in the JSON)
};

struct FrontEndResult {
  std::string input;
  int64_t max_image_pixels = kDefaultMaxImagePixels;  // of the options, for reading it again
  bool calibrated = false;
  Camera camera;              // the one verification used (source: file, EXIF or default)
  std::string geotag_source;  // the CSV, "exif", or "" (none)
  std::vector<std::optional<Geotag>> geotags;  // per frame
  std::vector<std::string> frame_names;
  std::vector<int> features_per_frame;
  std::vector<KeyFrameChoice> key_frames;
  std::vector<int> key_of_frame;  // per frame: the key frame (index) it follows
  std::vector<KeyFramePair> pairs;
  double loop_radius_m = 0;              // of the options
  int64_t loop_pairs_beyond_radius = 0;  // non-sequential key-frame pairs the gate kept out
  int max_frames_held = 0;               // most frames' features held at once (streaming)
  // Per key frame, for the back end (not in the JSON).
  std::vector<Features> key_features;
  std::vector<std::vector<uint8_t>> key_signatures;
  double seconds_features = 0, seconds_key_frames = 0, seconds_matching = 0;
};

// Throws IoError / InputError naming the input, ConfigError for options.
FrontEndResult RunFrontEnd(const FrontEndOptions& options);

// The result as JSON (see FORMATS-style description in the README).
std::string FrontEndToJson(const FrontEndResult& result);

}  // namespace bimodal
