// EXIF for simulated phone photos: what a phone writes about its lens, so
// that the pipeline learns each shot's focal length (shots are zoomed) the
// way it would from a real photo: FocalLength and the focal-plane
// resolution of a 1.4 um-pitch sensor, plus PixelX/YDimension, Make and
// Model. FocalLengthIn35mmFilm is left out on purpose: it is an integer
// number of millimetres (a 1-3% focal error), and readers prefer it.
#pragma once

#include <string>
#include <vector>

#include "shared/camera/camera.h"

namespace bimodal {

inline constexpr double kSimulatedPixelPitchMm = 0.0014;

// The JPEG `jpeg` with those tags for `camera` (its fx, width and height).
// Throws IoError naming `name` when Exiv2 cannot write them.
std::vector<unsigned char> WithCameraExif(const std::vector<unsigned char>& jpeg,
                                          const Camera& camera, const std::string& name);

}  // namespace bimodal
