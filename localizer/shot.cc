#include "localizer/shot.h"

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "shared/camera/exif.h"
#include "shared/camera/intrinsics_io.h"
#include "shared/util/error.h"
#include "shared/util/log.h"

namespace bimodal {
namespace {

// The map's camera for a w x h shot: the same aspect ratio (to 1%), scaled.
std::optional<Camera> MapCameraFor(const Map& map, int width, int height) {
  if (map.cameras.empty()) return std::nullopt;
  Camera camera = map.cameras.front().camera;
  const double sx = static_cast<double>(width) / camera.width;
  const double sy = static_cast<double>(height) / camera.height;
  if (std::abs(sx / sy - 1.0) > 0.01) return std::nullopt;
  // Pixel centres at integers: x' + 0.5 = s (x + 0.5).
  camera.fx *= sx;
  camera.fy *= sy;
  camera.cx = sx * (camera.cx + 0.5) - 0.5;
  camera.cy = sy * (camera.cy + 0.5) - 0.5;
  camera.width = width;
  camera.height = height;
  return camera;
}

}  // namespace

Shot LoadShot(const std::string& path, const std::string& intrinsics_path, const Map& map,
              int64_t max_image_pixels) {
  if (!std::filesystem::is_regular_file(path)) throw IoError(path, "no such image file");
  CheckImageHeaderPixels(path, max_image_pixels);
  CheckJpegComplete(path);
  Shot shot;
  shot.path = path;
  shot.image = cv::imread(path, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  if (shot.image.empty()) throw IoError(path, "cannot decode the image (JPEG, PNG, ...)");
  const int width = shot.image.cols, height = shot.image.rows;
  CheckImagePixels(path, width, height, max_image_pixels);
  if (width < 16 || height < 16) {
    throw InputError(path, 0, "image",
                     "image is " + std::to_string(width) + "x" + std::to_string(height) +
                         ", too small to localize");
  }
  if (!intrinsics_path.empty()) {
    shot.camera = ReadIntrinsics(intrinsics_path);
    if (shot.camera.width != width || shot.camera.height != height) {
      throw InputError(intrinsics_path, 0, "image_width",
                       "intrinsics are for " + std::to_string(shot.camera.width) + "x" +
                           std::to_string(shot.camera.height) + ", the shot " + path + " is " +
                           std::to_string(width) + "x" + std::to_string(height));
    }
    shot.intrinsics_source = "file";
    return shot;
  }
  std::optional<Camera> exif;
  try {
    exif = CameraFromExif(ReadExif(path));
  } catch (const InputError&) {
    exif.reset();  // unreadable metadata: the image itself decoded, so fall back
  } catch (const IoError&) {
    exif.reset();  // a format Exiv2 does not know
  }
  if (exif && exif->width == width && exif->height == height) {
    shot.camera = *exif;
    shot.intrinsics_source = "exif";
  } else if (std::optional<Camera> from_map = MapCameraFor(map, width, height)) {
    shot.camera = *from_map;
    shot.intrinsics_source = "map";
  } else {
    LogWarning() << path << ": no intrinsics file, no EXIF focal length and a size unlike the "
                 << "map's camera; assuming a 60-degree field of view";
    shot.camera = DefaultCamera(width, height);
    shot.intrinsics_source = "default";
  }
  return shot;
}

}  // namespace bimodal
