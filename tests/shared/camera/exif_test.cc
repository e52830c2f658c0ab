#include "shared/camera/exif.h"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <exiv2/exiv2.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "shared/util/error.h"
#include "shared/util/file.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

using testing::TempDir;
using testing::WriteTextFile;

constexpr double kPi = 3.14159265358979323846;

// A small grey JPEG written by OpenCV, then tagged by Exiv2 with `tags`
// (key, value as Exiv2 parses it for the tag's default type).
std::string TaggedJpeg(const TempDir& dir, const std::string& name, int width, int height,
                       const std::vector<std::pair<std::string, std::string>>& tags) {
  std::string path = dir.File(name);
  if (!cv::imwrite(path, cv::Mat(height, width, CV_8UC3, cv::Scalar(90, 120, 150)))) {
    throw std::runtime_error("cannot write " + path);
  }
  if (!tags.empty()) {
    const auto image = Exiv2::ImageFactory::open(path);
    image->readMetadata();
    Exiv2::ExifData& exif = image->exifData();
    for (const auto& [key, value] : tags) exif[key] = value;
    image->writeMetadata();
  }
  return path;
}

TEST(ReadExifTest, ReadsFocalLengthsGpsAndMake) {
  TempDir dir;
  const std::string path = TaggedJpeg(dir, "tagged.jpg", 64, 48,
                                      {{"Exif.Image.Make", "Acme  "},
                                       {"Exif.Image.Model", "Phone 9"},
                                       {"Exif.Image.Orientation", "6"},
                                       {"Exif.Photo.FocalLength", "43/10"},
                                       {"Exif.Photo.FocalLengthIn35mmFilm", "28"},
                                       {"Exif.Photo.FocalPlaneXResolution", "4000/1"},
                                       {"Exif.Photo.FocalPlaneYResolution", "5000/2"},
                                       {"Exif.Photo.FocalPlaneResolutionUnit", "3"},
                                       {"Exif.Photo.PixelXDimension", "128"},
                                       {"Exif.Photo.PixelYDimension", "96"},
                                       {"Exif.GPSInfo.GPSLatitudeRef", "S"},
                                       {"Exif.GPSInfo.GPSLatitude", "33/1 52/1 3015/100"},
                                       {"Exif.GPSInfo.GPSLongitudeRef", "W"},
                                       {"Exif.GPSInfo.GPSLongitude", "70/1 30/1 0/1"},
                                       {"Exif.GPSInfo.GPSAltitudeRef", "1"},
                                       {"Exif.GPSInfo.GPSAltitude", "25/2"}});
  const ExifInfo exif = ReadExif(path);
  EXPECT_EQ(exif.width, 64);
  EXPECT_EQ(exif.height, 48);
  EXPECT_EQ(exif.make, "Acme");
  EXPECT_EQ(exif.model, "Phone 9");
  EXPECT_EQ(exif.orientation, 6);
  ASSERT_TRUE(exif.focal_length_mm && exif.focal_length_35mm);
  EXPECT_DOUBLE_EQ(*exif.focal_length_mm, 4.3);
  EXPECT_DOUBLE_EQ(*exif.focal_length_35mm, 28.0);
  ASSERT_TRUE(exif.focal_plane_x_res_per_mm && exif.focal_plane_y_res_per_mm);
  EXPECT_DOUBLE_EQ(*exif.focal_plane_x_res_per_mm, 400.0);  // per cm -> per mm
  EXPECT_DOUBLE_EQ(*exif.focal_plane_y_res_per_mm, 250.0);
  EXPECT_EQ(exif.exif_width, 128);
  EXPECT_EQ(exif.exif_height, 96);
  ASSERT_TRUE(exif.gps_lat_deg && exif.gps_lon_deg && exif.gps_alt_m);
  EXPECT_NEAR(*exif.gps_lat_deg, -(33.0 + 52.0 / 60.0 + 30.15 / 3600.0), 1e-12);
  EXPECT_NEAR(*exif.gps_lon_deg, -70.5, 1e-12);
  EXPECT_DOUBLE_EQ(*exif.gps_alt_m, -12.5);
}

TEST(ReadExifTest, UnknownValuesAreUnset) {
  TempDir dir;
  const std::string path = TaggedJpeg(dir, "unknown.jpg", 40, 30,
                                      {{"Exif.Photo.FocalLength", "0/0"},
                                       {"Exif.Photo.FocalLengthIn35mmFilm", "0"},
                                       {"Exif.Photo.FocalPlaneXResolution", "300/1"},
                                       {"Exif.Photo.FocalPlaneResolutionUnit", "1"},
                                       {"Exif.GPSInfo.GPSLatitudeRef", "N"},
                                       {"Exif.GPSInfo.GPSLatitude", "0/0 0/0 0/0"},
                                       {"Exif.GPSInfo.GPSLongitudeRef", "E"},
                                       {"Exif.GPSInfo.GPSLongitude", "13/1 0/1 0/1"}});
  const ExifInfo exif = ReadExif(path);
  EXPECT_EQ(exif.width, 40);
  EXPECT_FALSE(exif.focal_length_mm);
  EXPECT_FALSE(exif.focal_length_35mm);
  EXPECT_FALSE(exif.focal_plane_x_res_per_mm);  // unit 1: no absolute unit
  EXPECT_FALSE(exif.gps_lat_deg);
  EXPECT_FALSE(exif.gps_lon_deg);  // half a position is dropped
  EXPECT_FALSE(exif.gps_alt_m);
}

TEST(ReadExifTest, ImageWithoutExif) {
  TempDir dir;
  const ExifInfo exif = ReadExif(TaggedJpeg(dir, "plain.jpg", 33, 21, {}));
  EXPECT_EQ(exif.width, 33);
  EXPECT_EQ(exif.height, 21);
  EXPECT_FALSE(exif.focal_length_mm);
  EXPECT_FALSE(exif.gps_lat_deg);
  EXPECT_EQ(exif.orientation, 1);
  EXPECT_TRUE(exif.make.empty());
}

TEST(ReadExifTest, OutOfRangeLatitudeNamesTheTag) {
  TempDir dir;
  const std::string path = TaggedJpeg(dir, "bad_gps.jpg", 16, 16,
                                      {{"Exif.GPSInfo.GPSLatitude", "95/1 0/1 0/1"},
                                       {"Exif.GPSInfo.GPSLongitude", "13/1 0/1 0/1"}});
  try {
    ReadExif(path);
    ADD_FAILURE() << "accepted latitude 95";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), "Exif.GPSInfo.GPSLatitude");
  }
}

TEST(ReadExifTest, MissingOrNonImageFileIsIoError) {
  TempDir dir;
  EXPECT_THROW(ReadExif(dir.File("absent.jpg")), IoError);
  const std::string text = dir.File("notes.jpg");
  WriteTextFile(text, "not an image at all\n");
  try {
    ReadExif(text);
    ADD_FAILURE() << "accepted a text file";
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), text);
  }
}

TEST(ReadExifTest, TruncatedImageIsInputError) {
  TempDir dir;
  const std::string whole =
      TaggedJpeg(dir, "whole.jpg", 64, 48, {{"Exif.Photo.FocalLength", "4/1"}});
  const std::string bytes = ReadFileToString(whole);
  const std::string truncated = dir.File("truncated.jpg");
  WriteTextFile(truncated, bytes.substr(0, bytes.size() / 2));
  try {
    ReadExif(truncated);
    ADD_FAILURE() << "accepted a truncated JPEG";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), truncated);
  }
}

TEST(ImagePixelsTest, AHeaderClaimingTooManyPixelsIsRefusedBeforeDecoding) {
  TempDir dir;
  const std::string small = TaggedJpeg(dir, "small.jpg", 64, 48, {});
  // 64 x 48 = 3072 pixels: the limit is inclusive.
  EXPECT_NO_THROW(CheckImageHeaderPixels(small, 3072));
  EXPECT_THROW(CheckImageHeaderPixels(small, 3071), InputError);
  // 20000 x 20000 claimed by the header: decoded, 1.2 GB of BGR.
  const std::string huge = dir.File("huge.jpg");
  testing::WriteJpegClaimingSize(small, 20000, 20000, huge);
  try {
    CheckImageHeaderPixels(huge, kDefaultMaxImagePixels);
    ADD_FAILURE() << "accepted a 20000 x 20000 header";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), huge);
    EXPECT_EQ(e.field(), "image");
    EXPECT_THAT(e.message(), ::testing::HasSubstr("20000x20000, 400000000 pixels"));
    EXPECT_THAT(e.message(), ::testing::HasSubstr("--max-image-pixels"));
  }
  // A file whose header Exiv2 cannot read passes, for the decoder's check.
  const std::string text = dir.File("notes.jpg");
  WriteTextFile(text, "not an image at all\n");
  EXPECT_NO_THROW(CheckImageHeaderPixels(text, 1));
  EXPECT_THROW(CheckImagePixels(text, 2, 1, 1), InputError);
  EXPECT_NO_THROW(CheckImagePixels(text, 1, 1, 1));
}

TEST(ImagePixelsTest, AJpegCutShortIsRefused) {
  TempDir dir;
  // With EXIF (an APP1 segment holding a thumbnail's markers would do too).
  const std::string whole =
      TaggedJpeg(dir, "whole.jpg", 64, 48, {{"Exif.Photo.FocalLength", "4/1"}});
  EXPECT_NO_THROW(CheckJpegComplete(whole));
  const std::string bytes = ReadFileToString(whole);
  const std::string cut = dir.File("cut.jpg");
  for (const size_t size : {bytes.size() - 2, bytes.size() * 2 / 3, size_t{40}}) {
    WriteTextFile(cut, bytes.substr(0, size));
    try {
      CheckJpegComplete(cut);
      ADD_FAILURE() << "accepted a JPEG cut to " << size << " bytes";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), cut);
      EXPECT_THAT(e.message(), ::testing::HasSubstr("truncated"));
    }
  }
  // Data after the end of image (phones append some) is not truncation.
  WriteTextFile(cut, bytes + "trailing data");
  EXPECT_NO_THROW(CheckJpegComplete(cut));
  // Not a JPEG: left to the decoder.
  WriteTextFile(cut, "not an image");
  EXPECT_NO_THROW(CheckJpegComplete(cut));
  EXPECT_THROW(CheckJpegComplete(dir.File("absent.jpg")), IoError);
}

TEST(CameraFromExifTest, FocalLengthIn35mmMatchesTheLongSide) {
  ExifInfo exif;
  exif.width = 4000;
  exif.height = 3000;
  exif.focal_length_35mm = 28.0;
  exif.focal_length_mm = 4.0;  // ignored: the 35 mm value comes first
  exif.focal_plane_x_res_per_mm = 1000.0;
  const std::optional<Camera> camera = CameraFromExif(exif);
  ASSERT_TRUE(camera);
  EXPECT_NEAR(camera->fx, 28.0 * 4000.0 / 36.0, 1e-9);
  EXPECT_EQ(camera->fy, camera->fx);
  EXPECT_EQ(camera->cx, 1999.5);
  EXPECT_EQ(camera->cy, 1499.5);
  EXPECT_TRUE(camera->distortion.empty());
  EXPECT_EQ(camera->source, IntrinsicsSource::kExif);
  EXPECT_NO_THROW(camera->Check("exif"));

  std::swap(exif.width, exif.height);  // portrait: same long side, same focal length
  EXPECT_NEAR(CameraFromExif(exif)->fx, 28.0 * 4000.0 / 36.0, 1e-9);
}

TEST(CameraFromExifTest, FocalPlaneResolutionPath) {
  ExifInfo exif;
  exif.width = 1600;
  exif.height = 1200;
  exif.focal_length_mm = 5.0;
  exif.focal_plane_x_res_per_mm = 200.0;
  exif.focal_plane_y_res_per_mm = 210.0;
  std::optional<Camera> camera = CameraFromExif(exif);
  ASSERT_TRUE(camera);
  EXPECT_NEAR(camera->fx, 1000.0, 1e-9);
  EXPECT_NEAR(camera->fy, 1050.0, 1e-9);
  EXPECT_EQ(camera->cx, 799.5);
  EXPECT_EQ(camera->cy, 599.5);

  // Resized to half of what the camera wrote: the resolution tag is stale.
  exif.exif_width = 3200;
  exif.exif_height = 2400;
  camera = CameraFromExif(exif);
  ASSERT_TRUE(camera);
  EXPECT_NEAR(camera->fx, 500.0, 1e-9);
  EXPECT_NEAR(camera->fy, 525.0, 1e-9);

  exif.focal_plane_y_res_per_mm.reset();  // square pixels assumed
  EXPECT_NEAR(CameraFromExif(exif)->fy, 500.0, 1e-9);
}

TEST(CameraFromExifTest, NoUsableFocalLength) {
  ExifInfo exif;
  exif.width = 640;
  exif.height = 480;
  EXPECT_FALSE(CameraFromExif(exif));
  exif.focal_length_mm = 4.0;  // without the focal-plane resolution, mm mean nothing
  EXPECT_FALSE(CameraFromExif(exif));
  exif.focal_length_35mm = 0.0;
  EXPECT_FALSE(CameraFromExif(exif));
  exif.focal_length_35mm = 35.0;
  exif.width = 0;
  EXPECT_FALSE(CameraFromExif(exif));
}

TEST(DefaultCameraTest, LongSideSpansTheFieldOfView) {
  const Camera camera = DefaultCamera(1280, 720, 60.0);
  EXPECT_EQ(camera.source, IntrinsicsSource::kDefault);
  EXPECT_NEAR(camera.fx, 640.0 / std::tan(30.0 * kPi / 180.0), 1e-9);
  EXPECT_EQ(camera.fy, camera.fx);
  EXPECT_EQ(camera.cx, 639.5);
  EXPECT_EQ(camera.cy, 359.5);
  // The outer edges of the outer pixels lie half a pixel beyond their centres.
  const Eigen::Vector3d left = camera.PixelToBearing({-0.5, camera.cy});
  const Eigen::Vector3d right = camera.PixelToBearing({1279.5, camera.cy});
  EXPECT_NEAR(std::acos(left.dot(right)) * 180.0 / kPi, 60.0, 1e-9);
  EXPECT_NO_THROW(camera.Check("default"));

  EXPECT_NEAR(DefaultCamera(480, 640).fx, 320.0 / std::tan(30.0 * kPi / 180.0), 1e-9);
}

TEST(DefaultCameraTest, RejectsBadArguments) {
  EXPECT_THROW(DefaultCamera(0, 480), ConfigError);
  EXPECT_THROW(DefaultCamera(640, -1), ConfigError);
  EXPECT_THROW(DefaultCamera(640, 480, 0.0), ConfigError);
  EXPECT_THROW(DefaultCamera(640, 480, 180.0), ConfigError);
}

}  // namespace
}  // namespace bimodal
