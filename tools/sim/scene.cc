#include "tools/sim/scene.h"

#include <algorithm>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace bimodal {
namespace {

// One level down: the binomial filter [1 3 3 1] / 8 centred half a texel to the
// right of (and below) each even texel, then every second texel. Level k + 1
// texel i is thus the filtered level k around coordinate 2 i + 0.5, which is
// the convention (i + 0.5) * 2 - 0.5 the renderer relies on. cv::pyrDown
// would centre it on 2 i instead (its 5-tap kernel is odd), shifting level k
// by (2^k - 1) / 2 level-0 texels, up to half a pixel on screen.
cv::Mat Downsample(const cv::Mat& level) {
  const cv::Mat kernel = (cv::Mat_<float>(4, 1) << 0.125f, 0.375f, 0.375f, 0.125f);
  cv::Mat filtered;
  // Anchor 1: output x sums inputs x - 1 .. x + 2, centred on x + 0.5.
  cv::sepFilter2D(level, filtered, -1, kernel, kernel, cv::Point(1, 1), 0.0, cv::BORDER_REPLICATE);
  cv::Mat next((level.rows + 1) / 2, (level.cols + 1) / 2, level.type());
  const size_t pixel_bytes = level.elemSize();
  for (int y = 0; y < next.rows; ++y) {
    const uchar* source = filtered.ptr(2 * y);
    uchar* target = next.ptr(y);
    for (int x = 0; x < next.cols; ++x) {
      std::memcpy(target + x * pixel_bytes, source + 2 * x * pixel_bytes, pixel_bytes);
    }
  }
  return next;
}

}  // namespace

void BuildMipmaps(Texture& texture) {
  texture.levels.assign(1, texture.image);
  texture.alpha_levels.clear();
  if (!texture.alpha.empty()) texture.alpha_levels.push_back(texture.alpha);
  // Down to about 8 x 8; an elongated texture stops when its short side is
  // one texel (it cannot be halved any further).
  while (std::max(texture.levels.back().cols, texture.levels.back().rows) > 8 &&
         std::min(texture.levels.back().cols, texture.levels.back().rows) > 1) {
    texture.levels.push_back(Downsample(texture.levels.back()));
    if (!texture.alpha_levels.empty()) {
      texture.alpha_levels.push_back(Downsample(texture.alpha_levels.back()));
    }
  }
}

const char* SurfaceKindName(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kFacade:
      return "facade";
    case SurfaceKind::kGround:
      return "ground";
    case SurfaceKind::kCar:
      return "car";
    case SurfaceKind::kPole:
      return "pole";
    case SurfaceKind::kTree:
      return "tree";
    case SurfaceKind::kPerson:
      return "person";
    case SurfaceKind::kVehicle:
      return "vehicle";
  }
  return "unknown";
}

bool IsOccluder(SurfaceKind kind) {
  return kind == SurfaceKind::kPerson || kind == SurfaceKind::kVehicle;
}

}  // namespace bimodal
