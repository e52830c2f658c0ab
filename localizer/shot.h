// A shot: the user's photo, read as the mapper reads frames (EXIF orientation
// ignored, so that pixels and intrinsics agree), and its camera.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "shared/camera/camera.h"
#include "shared/camera/exif.h"
#include "shared/map/map.h"

namespace bimodal {

struct Shot {
  std::string path;
  cv::Mat image;  // BGR, 8 bits, full resolution
  Camera camera;  // in the pixels of `image`
  // "file", "exif", "map" (the map's camera, scaled to the shot's size when
  // the aspect ratio agrees) or "default" (a 60-degree field of view).
  std::string intrinsics_source;
};

// Reads `path` (JPEG, PNG, anything OpenCV decodes). Intrinsics: the file at
// `intrinsics_path` when given (its size must be the image's), else the
// image's EXIF focal length, else the map's first camera when the aspect ratio
// agrees, else a 60-degree default (with a warning). Throws IoError when the
// image cannot be read, InputError (naming the file and field) when it is
// empty, a JPEG cut short, larger than `max_image_pixels` (refused from its
// header before decoding, see CheckImageHeaderPixels) or the intrinsics do
// not fit it.
Shot LoadShot(const std::string& path, const std::string& intrinsics_path, const Map& map,
              int64_t max_image_pixels = kDefaultMaxImagePixels);

}  // namespace bimodal
