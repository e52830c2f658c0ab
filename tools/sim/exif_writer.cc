#include "tools/sim/exif_writer.h"

#include <cmath>
#include <cstdint>
#include <mutex>

#include <exiv2/exiv2.hpp>

#include "shared/util/error.h"

namespace bimodal {

std::vector<unsigned char> WithCameraExif(const std::vector<unsigned char>& jpeg,
                                          const Camera& camera, const std::string& name) {
  // Exiv2 0.27 keeps process-wide tables; shots are written from several
  // threads.
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  try {
    auto image = Exiv2::ImageFactory::open(jpeg.data(), static_cast<long>(jpeg.size()));
    if (image.get() == nullptr) throw IoError(name, "Exiv2 cannot open the encoded JPEG");
    image->readMetadata();
    Exiv2::ExifData& exif = image->exifData();
    exif["Exif.Image.Make"] = "bimodal";
    exif["Exif.Image.Model"] = "simulated phone";
    // Rationals in micrometres and pixels per centimetre (resolution unit 3).
    const auto focal_um =
        static_cast<int32_t>(std::lround(camera.fx * kSimulatedPixelPitchMm * 1000));
    exif["Exif.Photo.FocalLength"] = Exiv2::URational(focal_um, 1000);
    const auto per_cm = static_cast<int32_t>(std::lround(10.0 / kSimulatedPixelPitchMm * 1000));
    exif["Exif.Photo.FocalPlaneXResolution"] = Exiv2::URational(per_cm, 1000);
    exif["Exif.Photo.FocalPlaneYResolution"] = Exiv2::URational(per_cm, 1000);
    exif["Exif.Photo.FocalPlaneResolutionUnit"] = static_cast<uint16_t>(3);
    exif["Exif.Photo.PixelXDimension"] = static_cast<uint32_t>(camera.width);
    exif["Exif.Photo.PixelYDimension"] = static_cast<uint32_t>(camera.height);
    image->writeMetadata();
    Exiv2::BasicIo& io = image->io();
    io.seek(0, Exiv2::BasicIo::beg);
    const Exiv2::DataBuf buffer = io.read(static_cast<long>(io.size()));
    return std::vector<unsigned char>(buffer.pData_, buffer.pData_ + buffer.size_);
  } catch (const Exiv2::AnyError& e) {
    throw IoError(name, std::string("cannot write EXIF: ") + e.what());
  }
}

}  // namespace bimodal
