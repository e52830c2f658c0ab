// Intrinsics and GPS from JPEG EXIF (through Exiv2), for when no intrinsics
// file is given.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "shared/camera/camera.h"

namespace bimodal {

struct ExifInfo {
  int width = 0;   // pixels, of the image itself (not the EXIF tag)
  int height = 0;  // pixels
  std::optional<double> focal_length_mm;
  std::optional<double> focal_length_35mm;         // FocalLengthIn35mmFormat
  std::optional<double> focal_plane_x_res_per_mm;  // FocalPlaneXResolution / unit
  std::optional<double> focal_plane_y_res_per_mm;
  // PixelXDimension / PixelYDimension: the image size the focal-plane
  // resolution refers to (a resized image keeps the camera's value).
  std::optional<int> exif_width;
  std::optional<int> exif_height;
  int orientation = 1;  // EXIF Orientation 1..8; 5..8 swap the displayed axes
  std::optional<double> gps_lat_deg;
  std::optional<double> gps_lon_deg;
  std::optional<double> gps_alt_m;
  std::string make;
  std::string model;
};

// Reads the EXIF block and the pixel size; throws IoError if the file cannot be
// opened or is not an image Exiv2 understands, InputError naming the path (and
// the field "metadata", or the tag) when the image is truncated or its
// metadata corrupt or out of range. Tags that are absent, zero (EXIF's
// "unknown") or 0/0 are left unset.
ExifInfo ReadExif(const std::string& path);

// Images of more pixels than this are refused before decoding: decoded, a
// 20000 x 20000 photo takes 1.2 GB. Phone photos have 12 to 50 megapixels,
// a few 200; a 4K video frame has 8.3.
inline constexpr int64_t kDefaultMaxImagePixels = 100'000'000;

// Throws InputError(path, 0, "image", ...) when the image's header, read by
// Exiv2 without decoding the pixels, gives more than `max_pixels` pixels. A
// file whose header Exiv2 cannot read passes: OpenCV then decodes it within
// its own limit of 2^30 pixels, and the caller checks the decoded size with
// CheckImagePixels.
void CheckImageHeaderPixels(const std::string& path, int64_t max_pixels);
// The same check for a size known otherwise (decoded, or a video's frames).
void CheckImagePixels(const std::string& path, int64_t width, int64_t height, int64_t max_pixels);

// Throws InputError(path, 0, "image", ...) for a JPEG cut short (a truncated
// MMS photo or download): no end-of-image marker after its first scan.
// libjpeg decodes such a file with a warning and grey where the data ends.
// Other files pass (PNG's decoder refuses truncation itself). Throws IoError
// when the file cannot be read.
void CheckJpegComplete(const std::string& path);

// The camera EXIF implies (source kExif), or nullopt when EXIF has no usable
// focal length. The focal length in pixels comes from FocalLengthIn35mmFormat
// (f_px = f35 * max(width, height) / 36, the 36 mm side of the 35 mm frame
// matched to the longer image side), else from FocalLength and the focal-plane
// resolution (f_px = f_mm * res_per_mm, scaled by width / exif_width when the
// image was resized). Principal point at the image centre ((w - 1) / 2,
// (h - 1) / 2 in this project's pixel convention); no distortion. The size is
// the stored one: `orientation` is not applied.
std::optional<Camera> CameraFromExif(const ExifInfo& exif);

// A field-of-view default (source kDefault): focal length so that the longer
// image side spans `long_side_fov_deg`, principal point at the centre.
// Throws ConfigError unless the size is positive and 0 < fov < 180.
Camera DefaultCamera(int width, int height, double long_side_fov_deg = 60.0);

}  // namespace bimodal
