#include "shared/camera/intrinsics_io.h"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shared/util/error.h"
#include "shared/util/file.h"
#include "tests/helpers/expect_camera.h"
#include "tests/helpers/temp_dir.h"
#include "tests/helpers/test_data.h"

namespace bimodal {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;
using testing::WriteTextFile;

Camera TestCamera(std::vector<double> distortion) {
  Camera camera;
  camera.width = 1920;
  camera.height = 1080;
  // Values without a short decimal form, so that an inexact writer shows.
  camera.fx = 1500.0 / 3.0 * 2.9;
  camera.fy = 1450.123456789012345;
  camera.cx = 959.5 + 1e-11;
  camera.cy = 539.5 - 1.0 / 7.0;
  camera.distortion = std::move(distortion);
  return camera;
}

void ExpectSameCamera(const Camera& actual, const Camera& expected) {
  testing::ExpectSameIntrinsics(actual, expected);
  EXPECT_EQ(actual.source, IntrinsicsSource::kFile);
}

// Expects `path` to be refused with an InputError naming it and `field`.
void ExpectInputError(const std::string& path, const std::string& field,
                      const std::string& message_part = "") {
  try {
    ReadIntrinsics(path);
    ADD_FAILURE() << "accepted " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.message(), HasSubstr(message_part));
  }
}

const char* const kMatrixYaml =
    "camera_matrix: !!opencv-matrix\n"
    "   rows: 3\n   cols: 3\n   dt: d\n"
    "   data: [ 800., 0., 320., 0., 810., 240., 0., 0., 1. ]\n";

std::string Yaml(const std::string& body) { return "%YAML:1.0\n---\n" + body; }

class IntrinsicsRoundTripTest : public ::testing::TestWithParam<const char*> {};

TEST_P(IntrinsicsRoundTripTest, WriteThenReadIsExact) {
  TempDir dir;
  const std::vector<std::vector<double>> distortions = {
      {},
      {-0.28, 0.07, 1.2e-3, -5e-4},
      {-0.25, 0.09, 8e-4, -6e-4, -0.02 / 3.0},
      {0.3, -0.1, 1e-3, -5e-4, 0.01, 0.55, 0.05, 5e-300},
  };
  for (const auto& distortion : distortions) {
    const std::string path = dir.File("camera" + std::to_string(distortion.size()) + GetParam());
    const Camera camera = TestCamera(distortion);
    WriteIntrinsics(path, camera);
    ExpectSameCamera(ReadIntrinsics(path), camera);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, IntrinsicsRoundTripTest,
                         ::testing::Values(".yml", ".yaml", ".json", ".xml"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           return std::string(param_info.param + 1);
                         });

TEST(IntrinsicsIoTest, WritesOpenCvLayout) {
  TempDir dir;
  const std::string path = dir.File("camera.json");
  WriteIntrinsics(path, TestCamera({0.1, 0.0, 0.0, 0.0, 0.0}));
  const std::string text = ReadFileToString(path);
  EXPECT_THAT(text, HasSubstr("\"image_width\": 1920"));
  EXPECT_THAT(text, HasSubstr("\"camera_matrix\""));
  EXPECT_THAT(text, HasSubstr("\"opencv-matrix\""));
  EXPECT_THAT(text, HasSubstr("\"distortion_coefficients\""));
}

TEST(IntrinsicsIoTest, ReadsColumnVectorAndSequences) {
  TempDir dir;
  const std::string column = dir.File("column.yml");
  WriteTextFile(column, Yaml("image_width: 640\nimage_height: 480\n" + std::string(kMatrixYaml) +
                             "distortion_coefficients: !!opencv-matrix\n"
                             "   rows: 4\n   cols: 1\n   dt: f\n"
                             "   data: [ -0.25, 0.5, 0., 0. ]\n"));
  Camera camera = ReadIntrinsics(column);
  EXPECT_EQ(camera.distortion, (std::vector<double>{-0.25, 0.5, 0.0, 0.0}));
  EXPECT_EQ(camera.fx, 800.0);
  EXPECT_EQ(camera.cy, 240.0);

  const std::string sequences = dir.File("sequences.json");
  WriteTextFile(sequences,
                R"({"image_width": 640, "image_height": 480,
                    "camera_matrix": [800, 0, 320, 0, 810, 240, 0, 0, 1],
                    "distortion_coefficients": [0.1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]})");
  camera = ReadIntrinsics(sequences);
  EXPECT_EQ(camera.fy, 810.0);
  EXPECT_EQ(camera.distortion.size(), 8u);  // zero thin-prism and tilt terms dropped
}

TEST(IntrinsicsIoTest, MissingCameraMatrixNamesTheField) {
  TempDir dir;
  const std::string path = dir.File("no_matrix.yml");
  WriteTextFile(path, Yaml("image_width: 640\nimage_height: 480\n"
                           "distortion_coefficients: !!opencv-matrix\n"
                           "   rows: 1\n   cols: 4\n   dt: d\n   data: [ 0., 0., 0., 0. ]\n"));
  ExpectInputError(path, "camera_matrix", "missing");
}

TEST(IntrinsicsIoTest, MalformedFieldsNameTheField) {
  TempDir dir;
  const std::string distortion =
      "distortion_coefficients: !!opencv-matrix\n"
      "   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
  struct Case {
    std::string body, field, message;
  };
  const std::vector<Case> cases = {
      {"image_height: 480\n" + std::string(kMatrixYaml) + distortion, "image_width", "missing"},
      {"image_width: 640\nimage_height: abc\n" + std::string(kMatrixYaml) + distortion,
       "image_height", "integer"},
      {"image_width: 640\nimage_height: 0\n" + std::string(kMatrixYaml) + distortion,
       "image_height", "positive"},
      {"image_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: 2\n   cols: 2\n   dt: d\n   data: [ 1., 0., 0., 1. ]\n" +
           distortion,
       "camera_matrix", "3x3"},
      {"image_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 800., 0.5, 320., 0., 810., 240., 0., 0., 1. "
       "]\n" +
           distortion,
       "camera_matrix", "skew"},
      {"image_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: 3\n   cols: 3\n   dt: d\n   data: [ -800., 0., 320., 0., 810., 240., 0., 0., 1. "
       "]\n" +
           distortion,
       "camera_matrix", "fx"},
      {"image_width: 640\nimage_height: 480\n" + std::string(kMatrixYaml),
       "distortion_coefficients", "missing"},
      {"image_width: 640\nimage_height: 480\n" + std::string(kMatrixYaml) +
           "distortion_coefficients: !!opencv-matrix\n"
           "   rows: 1\n   cols: 3\n   dt: d\n   data: [ 0., 0., 0. ]\n",
       "distortion_coefficients", "4, 5 or 8"},
      {"image_width: 640\nimage_height: 480\n" + std::string(kMatrixYaml) +
           "distortion_coefficients: {rows: 1}\n",
       "distortion_coefficients", "opencv-matrix"},
      {"image_width: 640\nimage_height: 480\n" + std::string(kMatrixYaml) +
           "distortion_coefficients: !!opencv-matrix\n"
           "   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0. ]\n",
       "distortion_coefficients", "data holds 2 values"},
      {"image_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: 3\n   cols: 3\n   dt: d\n   data: [ .nan, 0., 320., 0., 810., 240., 0., 0., 1. "
       "]\n" +
           distortion,
       "camera_matrix", "non-finite"},
      // Found by intrinsics_fuzzer: rows x cols overflowed an int, and OpenCV
      // allocates what they say before reading the data.
      {"image_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: 2\n   cols: 2147483647\n   dt: d\n   data: [ 1., 0. ]\n" +
           distortion,
       "camera_matrix", "whole numbers from 0 to 16"},
      {"image_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: -3\n   cols: 3\n   dt: d\n   data: [ 1., 0. ]\n" +
           distortion,
       "camera_matrix", "whole numbers from 0 to 16"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = dir.File("case" + std::to_string(i) + ".yml");
    WriteTextFile(path, Yaml(cases[i].body));
    SCOPED_TRACE(cases[i].body);
    ExpectInputError(path, cases[i].field, cases[i].message);
  }
}

TEST(IntrinsicsIoTest, NonexistentFileOrFolderIsIoError) {
  TempDir dir;
  EXPECT_THROW(ReadIntrinsics(dir.File("absent.yml")), IoError);
  EXPECT_THROW(ReadIntrinsics(dir.path()), IoError);
}

TEST(IntrinsicsIoTest, MalformedYamlNamesTheFile) {
  TempDir dir;
  const std::string path = dir.File("broken.yml");
  WriteTextFile(path, Yaml("image_width: [640, 480\nimage_height: 480\n"));
  ExpectInputError(path, "");
  try {
    ReadIntrinsics(path);
  } catch (const InputError& e) {
    EXPECT_GE(e.line(), 3) << "OpenCV's parse error carries the line: " << e.what();
  }
  const std::string json = dir.File("broken.json");
  WriteTextFile(json, "{\"image_width\": ");
  ExpectInputError(json, "");
  const std::string empty = dir.File("empty.yml");
  WriteTextFile(empty, "");
  ExpectInputError(empty, "");
  // Found by intrinsics_fuzzer: OpenCV 4.6's XML parser crashed (a null
  // pointer) on a NUL byte in the declaration; the reader refuses NUL bytes.
  const std::string nul = dir.File("nul.xml");
  WriteTextFile(nul, std::string("<?xml ver=\0\xff\0\0\0\x04", 16));
  ExpectInputError(nul, "", "NUL byte");
  WriteTextFile(nul, std::string("%YAML:1.0\n---\nimage_width: 6\0"
                                 "40\n",
                                 32));
  try {
    ReadIntrinsics(nul);
    ADD_FAILURE() << "accepted a NUL byte";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
  }
  // Found by intrinsics_fuzzer this stop: OpenCV 4.6's XML parser crashed
  // (a null pointer) on an attribute cut off before its value at the end of
  // the file, and its YAML parser looped for ever on "---" with text after
  // it followed by a "--" line. Both are refused before OpenCV sees them.
  const std::string cut = dir.File("cut.xml");
  for (const char* text :
       {"<?xml version= ", "<?xml version=\"1.0\"?>\n<opencv_storage>\n<a x=\n\n",
        "<?xml version=\"1.0\"?>\n<opencv_storage>\n<a>\n <?xml version= "}) {
    WriteTextFile(cut, text);
    ExpectInputError(cut, "", "attribute without its value");
  }
  const std::string marker = dir.File("marker.yml");
  WriteTextFile(marker, "%YAML:1.0\n---Y: 0\n--\n-");
  ExpectInputError(marker, "", "document marker");
  try {
    ReadIntrinsics(marker);
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
  }
  // A marker with a space after it is still a marker: the file is read on
  // (and refused here for its missing field, not its marker).
  WriteTextFile(marker, "%YAML:1.0\n--- \nimage_width: 640\n");
  ExpectInputError(marker, "image_height", "missing");
}

// The inputs intrinsics_fuzzer found (crashes, overflows, escaping
// exceptions), kept in tests/fuzz/regressions: each is refused as input.
TEST(IntrinsicsIoTest, FuzzFindingsAreRefused) {
  const std::filesystem::path folder =
      std::filesystem::path(testing::SourceRoot()) / "tests/fuzz/regressions/intrinsics";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    SCOPED_TRACE(entry.path().string());
    EXPECT_THROW(ReadIntrinsics(entry.path().string()), InputError);
    ++files;
  }
  EXPECT_GE(files, 9);
}

TEST(IntrinsicsIoTest, WriteRefusesUnknownExtensionAndBadCamera) {
  TempDir dir;
  EXPECT_THROW(WriteIntrinsics(dir.File("camera.txt"), TestCamera({})), IoError);
  Camera bad = TestCamera({0.1});
  EXPECT_THROW(WriteIntrinsics(dir.File("camera.yml"), bad), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.File("camera.yml")));
  EXPECT_THROW(WriteIntrinsics(dir.File("missing_folder/camera.yml"), TestCamera({})), IoError);
}

}  // namespace
}  // namespace bimodal
