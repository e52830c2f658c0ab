#include "shared/camera/exif.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include <exiv2/exiv2.hpp>

#include "shared/util/error.h"
#include "shared/util/file.h"

namespace bimodal {
namespace {

// The 36 mm x 24 mm frame that FocalLengthIn35mmFormat refers to.
constexpr double kFullFrameLongSideMm = 36.0;
constexpr double kPi = 3.14159265358979323846;

const Exiv2::Exifdatum* Find(const Exiv2::ExifData& data, const char* key) {
  const auto it = data.findKey(Exiv2::ExifKey(key));
  if (it == data.end() || it->count() == 0) return nullptr;
  return &*it;
}

// Component `n` of a rational (or integer) tag; nullopt for 0/0, which cameras
// write for "unknown".
std::optional<double> Rational(const Exiv2::Exifdatum* datum, long n = 0) {
  if (datum == nullptr || datum->count() <= n) return std::nullopt;
  const Exiv2::Rational r = datum->toRational(n);
  if (r.second == 0) return std::nullopt;
  const double value = static_cast<double>(r.first) / r.second;
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

// A positive quantity: zero is EXIF's "unknown" for focal lengths and sizes.
std::optional<double> Positive(const Exiv2::ExifData& data, const char* key) {
  const std::optional<double> value = Rational(Find(data, key));
  if (!value || !(*value > 0.0)) return std::nullopt;
  return value;
}

std::optional<int> PositiveInt(const Exiv2::ExifData& data, const char* key) {
  const Exiv2::Exifdatum* datum = Find(data, key);
  if (datum == nullptr) return std::nullopt;
  const long value = datum->toLong(0);
  if (value <= 0) return std::nullopt;
  return static_cast<int>(value);
}

std::string Text(const Exiv2::ExifData& data, const char* key) {
  const Exiv2::Exifdatum* datum = Find(data, key);
  if (datum == nullptr) return {};
  std::string text = datum->toString();
  // ASCII tags are NUL-padded or space-padded to a fixed length by some cameras.
  const size_t end = text.find_last_not_of(std::string(" \t\0", 3));
  return end == std::string::npos ? std::string() : text.substr(0, end + 1);
}

// Pixels per millimetre from a focal-plane resolution and its unit
// (EXIF: 2 = inch, 3 = cm; 4 = mm and 5 = um occur in the wild).
std::optional<double> PerMillimetre(std::optional<double> resolution, long unit) {
  if (!resolution || !(*resolution > 0.0)) return std::nullopt;
  switch (unit) {
    case 2:
      return *resolution / 25.4;
    case 3:
      return *resolution / 10.0;
    case 4:
      return *resolution;
    case 5:
      return *resolution * 1000.0;
    default:
      return std::nullopt;  // 1 = no absolute unit
  }
}

void ReadFocalPlane(const Exiv2::ExifData& data, ExifInfo* info) {
  // The Exif IFD holds these tags; a few cameras put the TIFF/EP ones in IFD0.
  for (const char* group : {"Exif.Photo.", "Exif.Image."}) {
    const std::string prefix(group);
    const std::optional<double> x_res = Positive(data, (prefix + "FocalPlaneXResolution").c_str());
    if (!x_res) continue;
    const std::optional<double> y_res = Positive(data, (prefix + "FocalPlaneYResolution").c_str());
    const Exiv2::Exifdatum* unit_datum = Find(data, (prefix + "FocalPlaneResolutionUnit").c_str());
    const long unit = unit_datum == nullptr ? 2 : unit_datum->toLong(0);  // EXIF's default: inch
    info->focal_plane_x_res_per_mm = PerMillimetre(x_res, unit);
    info->focal_plane_y_res_per_mm = PerMillimetre(y_res, unit);
    if (info->focal_plane_x_res_per_mm) return;
  }
}

// Degrees from the (degrees, minutes, seconds) rationals, signed by the
// reference ("S" or "W" negative).
std::optional<double> Coordinate(const Exiv2::ExifData& data, const char* key, const char* ref_key,
                                 char negative_ref, double limit, const std::string& path) {
  const Exiv2::Exifdatum* datum = Find(data, key);
  if (datum == nullptr) return std::nullopt;
  double degrees = 0.0;
  double scale = 1.0;
  for (long i = 0; i < std::min<long>(3, datum->count()); ++i, scale /= 60.0) {
    const std::optional<double> part = Rational(datum, i);
    if (!part) return std::nullopt;  // 0/0: a phone without a fix
    degrees += *part * scale;
  }
  const std::string ref = Text(data, ref_key);
  if (!ref.empty() && std::toupper(static_cast<unsigned char>(ref[0])) == negative_ref) {
    degrees = -degrees;
  }
  if (!(std::abs(degrees) <= limit)) {
    throw InputError(path, 0, key, "out of range: " + std::to_string(degrees) + " degrees");
  }
  return degrees;
}

void ReadGps(const Exiv2::ExifData& data, const std::string& path, ExifInfo* info) {
  info->gps_lat_deg =
      Coordinate(data, "Exif.GPSInfo.GPSLatitude", "Exif.GPSInfo.GPSLatitudeRef", 'S', 90.0, path);
  info->gps_lon_deg = Coordinate(data, "Exif.GPSInfo.GPSLongitude", "Exif.GPSInfo.GPSLongitudeRef",
                                 'W', 180.0, path);
  if (!info->gps_lat_deg || !info->gps_lon_deg) {
    info->gps_lat_deg.reset();  // half a position is no position
    info->gps_lon_deg.reset();
  }
  info->gps_alt_m = Rational(Find(data, "Exif.GPSInfo.GPSAltitude"));
  const Exiv2::Exifdatum* alt_ref = Find(data, "Exif.GPSInfo.GPSAltitudeRef");
  if (info->gps_alt_m && alt_ref != nullptr && alt_ref->toLong(0) == 1) {
    *info->gps_alt_m = -*info->gps_alt_m;  // 1: below sea level
  }
}

ExifInfo ReadExifData(const Exiv2::Image& image, const std::string& path) {
  ExifInfo info;
  info.width = image.pixelWidth();
  info.height = image.pixelHeight();
  const Exiv2::ExifData& data = image.exifData();
  info.focal_length_mm = Positive(data, "Exif.Photo.FocalLength");
  info.focal_length_35mm = Positive(data, "Exif.Photo.FocalLengthIn35mmFilm");
  ReadFocalPlane(data, &info);
  info.exif_width = PositiveInt(data, "Exif.Photo.PixelXDimension");
  info.exif_height = PositiveInt(data, "Exif.Photo.PixelYDimension");
  const std::optional<int> orientation = PositiveInt(data, "Exif.Image.Orientation");
  if (orientation && *orientation <= 8) info.orientation = *orientation;
  ReadGps(data, path, &info);
  info.make = Text(data, "Exif.Image.Make");
  info.model = Text(data, "Exif.Image.Model");
  return info;
}

Camera CentredCamera(int width, int height, double fx, double fy, IntrinsicsSource source) {
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = fx;
  camera.fy = fy;
  // Pixel (0, 0) is the centre of the top-left pixel, so the image centre lies
  // half a pixel short of width / 2.
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  camera.source = source;
  return camera;
}

}  // namespace

ExifInfo ReadExif(const std::string& path) {
  // Exiv2 reports a missing file and an unknown format from open(), and a
  // truncated file or broken metadata (bad offsets, wrong types) from
  // readMetadata(): the first is an I/O problem, the second bad input.
  decltype(Exiv2::ImageFactory::open(path)) image;  // auto_ptr in 0.27, unique_ptr in 0.28
  try {
    image = Exiv2::ImageFactory::open(path);
  } catch (const Exiv2::AnyError& e) {
    throw IoError(path, std::string("not an image Exiv2 can read: ") + e.what());
  }
  if (image.get() == nullptr) throw IoError(path, "not an image Exiv2 can read");
  try {
    image->readMetadata();
  } catch (const Exiv2::AnyError& e) {
    throw InputError(path, 0, "metadata", e.what());
  }
  return ReadExifData(*image, path);
}

void CheckImagePixels(const std::string& path, int64_t width, int64_t height, int64_t max_pixels) {
  if (width * height <= max_pixels) return;
  throw InputError(path, 0, "image",
                   "the image is " + std::to_string(width) + "x" + std::to_string(height) + ", " +
                       std::to_string(width * height) + " pixels, more than the limit of " +
                       std::to_string(max_pixels) + " (--max-image-pixels)");
}

void CheckJpegComplete(const std::string& path) {
  const std::string bytes = ReadFileToString(path);
  if (bytes.size() < 3 || bytes.compare(0, 3, "\xFF\xD8\xFF") != 0) return;  // not a JPEG
  // Walk the marker segments (each FF xx and a big-endian length that counts
  // itself) to the first start of scan; an EXIF thumbnail, with its own
  // markers, sits inside APP1 and is skipped with it.
  size_t at = 2;
  while (at + 4 <= bytes.size() && static_cast<unsigned char>(bytes[at]) == 0xFF) {
    const auto marker = static_cast<unsigned char>(bytes[at + 1]);
    if (marker == 0xDA) break;  // start of scan
    if (marker == 0xFF) {       // a fill byte before a marker
      ++at;
      continue;
    }
    const size_t length = static_cast<size_t>(static_cast<unsigned char>(bytes[at + 2])) << 8 |
                          static_cast<unsigned char>(bytes[at + 3]);
    at += 2 + length;
  }
  // In the entropy-coded data a 0xFF byte is followed by 0x00 or a restart
  // marker, so FF D9 is the end of image.
  if (at + 4 > bytes.size() || bytes.find("\xFF\xD9", at) == std::string::npos) {
    throw InputError(path, 0, "image",
                     "the JPEG is truncated: no end-of-image marker after its data (" +
                         std::to_string(bytes.size()) + " bytes)");
  }
}

void CheckImageHeaderPixels(const std::string& path, int64_t max_pixels) {
  decltype(Exiv2::ImageFactory::open(path)) image;
  try {
    image = Exiv2::ImageFactory::open(path);
    if (image.get() == nullptr) return;
    image->readMetadata();
  } catch (const Exiv2::AnyError&) {
    return;  // not a header Exiv2 reads: the decoder's own limit applies
  }
  CheckImagePixels(path, image->pixelWidth(), image->pixelHeight(), max_pixels);
}

std::optional<Camera> CameraFromExif(const ExifInfo& exif) {
  if (exif.width <= 0 || exif.height <= 0) return std::nullopt;
  if (exif.focal_length_35mm && *exif.focal_length_35mm > 0.0) {
    const double f =
        *exif.focal_length_35mm * std::max(exif.width, exif.height) / kFullFrameLongSideMm;
    return CentredCamera(exif.width, exif.height, f, f, IntrinsicsSource::kExif);
  }
  if (!exif.focal_length_mm || !(*exif.focal_length_mm > 0.0) || !exif.focal_plane_x_res_per_mm ||
      !(*exif.focal_plane_x_res_per_mm > 0.0)) {
    return std::nullopt;
  }
  // The resolution counts pixels of the image the camera wrote; a resized copy
  // keeps the tag, so scale it by the resize (PixelXDimension -> actual width).
  const double x_scale = exif.exif_width ? static_cast<double>(exif.width) / *exif.exif_width : 1.0;
  const double y_scale =
      exif.exif_height ? static_cast<double>(exif.height) / *exif.exif_height : x_scale;
  const double y_res = exif.focal_plane_y_res_per_mm && *exif.focal_plane_y_res_per_mm > 0.0
                           ? *exif.focal_plane_y_res_per_mm
                           : *exif.focal_plane_x_res_per_mm;
  const double fx = *exif.focal_length_mm * *exif.focal_plane_x_res_per_mm * x_scale;
  const double fy = *exif.focal_length_mm * y_res * y_scale;
  if (!std::isfinite(fx) || !std::isfinite(fy) || !(fx > 0.0) || !(fy > 0.0)) return std::nullopt;
  return CentredCamera(exif.width, exif.height, fx, fy, IntrinsicsSource::kExif);
}

Camera DefaultCamera(int width, int height, double long_side_fov_deg) {
  CheckOption(width > 0 && height > 0, "DefaultCamera: image size must be positive, got " +
                                           std::to_string(width) + "x" + std::to_string(height));
  CheckOption(long_side_fov_deg > 0.0 && long_side_fov_deg < 180.0,
              "DefaultCamera: field of view must be in (0, 180) degrees, got " +
                  std::to_string(long_side_fov_deg));
  const double half_fov_rad = 0.5 * long_side_fov_deg * kPi / 180.0;
  const double f = 0.5 * std::max(width, height) / std::tan(half_fov_rad);
  return CentredCamera(width, height, f, f, IntrinsicsSource::kDefault);
}

}  // namespace bimodal
