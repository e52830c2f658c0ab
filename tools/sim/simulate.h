// The whole scenario, written as the files a user would bring
// (FORMATS.md), plus the ground truth:
//
//   scenario.json          the effective options (feed it back with --scenario)
//   camera.yml             intrinsics of the reference video (OpenCV FileStorage)
//   video.mp4              the reference video (MPEG-4 part 2, FFmpeg)
//   frames/frame_NNNNN.jpg the same frames as an image folder
//   geotags.csv            frame,lat,lon,alt,accuracy_m (GPS rate, noisy; accuracy_m
//                          is the per-axis horizontal sigma)
//   cells.csv              the base stations
//   reports.csv            measurement reports of every shot and track (long format)
//   shots.csv              image,report_id,track_id,time_s
//   shots/shot_NNNN.jpg    query shots (phone photos, with EXIF FocalLength and
//                          focal-plane resolution: each shot's zoomed focal length)
//   shots/camera.yml       the phone camera at zoom 1
//   truth/truth.csv        report_id,lat,lon,track_id,time_s: where each report was sent
//   truth/occlusion.csv    image,occluded_fraction of every shot
//   truth/radio-model.json the radio model the reports were drawn with
//   truth/shots/           COLMAP text model: each shot's true camera and pose
//   truth/frames/          COLMAP text model: each video frame's true pose, and
//                          the facade corners seen by two frames or more, with
//                          their exact projections (tools/sim/landmarks.h)
//
// All positions are in the ENU frame about scene.origin; altitudes ellipsoidal.
#pragma once

#include <cstdint>
#include <string>

#include "tools/sim/options.h"

namespace bimodal {

struct SimulationSummary {
  int frames = 0;
  double frame_rate_hz = 0.0;
  double route_length_m = 0.0;
  int geotags = 0;
  int shots = 0;  // query shots plus track shots
  int occluded_shots = 0;
  int tracks = 0;
  int reports = 0;  // of shots and tracks
  int cells = 0;
  int quads = 0;  // of the static scene
  int facades = 0;
  int landmarks = 0;       // in the truth model of the frames (seen twice or more)
  int photo_textures = 0;  // photographs found for the facades (0: procedural)
  double seconds = 0.0;
  uint64_t bytes = 0;  // written
};

struct SimulateRunOptions {
  bool overwrite = false;  // replace an existing non-empty output folder
};

// Generates the scenario into `folder`. Everything is written to a sibling
// temporary folder first and renamed into place at the end, so a failed run
// leaves an existing `folder` untouched. Throws ConfigError for bad options
// (before any work), IoError when `folder` exists (without `overwrite`) or
// cannot be written.
SimulationSummary Simulate(const SimulationOptions& options, const std::string& folder,
                           const SimulateRunOptions& run = {});

// A seed for one purpose and index, derived from the scenario's seed
// (SplitMix64 mixing), so streams do not overlap and adding shots does not
// change the frames.
uint64_t StreamSeed(uint64_t seed, uint64_t stream, uint64_t index = 0);

}  // namespace bimodal
