// Geotags for the frames of a sequence: from a geotags CSV keyed by image
// name, 0-based frame index or video time (FORMATS.md), each frame gets the
// tag given for it or, between two tagged frames, the linear interpolation
// of their positions and accuracies (flagged as interpolated); frames before
// the first tag or after the last get none. GPS is sampled far more slowly
// than video, so most frames of a video are interpolated.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "shared/map/map.h"
#include "shared/tables/geotags.h"

namespace bimodal {

struct FrameStamp {
  int index = 0;
  std::string name;
  double time_s = 0.0;
  bool from_video = false;
};

// Throws InputError naming the geotags file when its key cannot apply to
// these frames (time keys without a video) or when no tag matches any frame.
std::vector<std::optional<Geotag>> GeotagFrames(const GeotagTable& table,
                                                const std::vector<FrameStamp>& frames);

}  // namespace bimodal
