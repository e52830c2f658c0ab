#include "shared/camera/intrinsics_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/util/error.h"
#include "shared/util/file.h"

namespace bimodal {
namespace {

constexpr const char* kWidthField = "image_width";
constexpr const char* kHeightField = "image_height";
constexpr const char* kMatrixField = "camera_matrix";
constexpr const char* kDistortionField = "distortion_coefficients";

// OpenCV's own text of an exception: `err` is the message, except that
// OpenCV 4.6 swaps `err` and `func` for parse errors.
std::string OpenCvMessage(const cv::Exception& e) {
  if (e.code == cv::Error::StsParseError && e.func.find("): ") != std::string::npos) {
    return e.func;
  }
  return e.err.empty() ? std::string(e.what()) : e.err;
}

// A parse error's text reads "<file>(<line>): <message>"; the line goes into
// the InputError, so that it is printed as "file:line: message".
[[noreturn]] void ThrowParseError(const std::string& path, const cv::Exception& e) {
  const std::string text = OpenCvMessage(e);
  const size_t close = text.find("): ");
  const size_t open = close == std::string::npos ? close : text.rfind('(', close);
  if (e.code == cv::Error::StsParseError && open != std::string::npos) {
    const std::string digits = text.substr(open + 1, close - open - 1);
    if (!digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos) {
      throw InputError(path, std::stoll(digits), "", text.substr(close + 3));
    }
  }
  throw InputError(path, 0, "", "OpenCV cannot read it: " + text);
}

// The largest side of a matrix in an intrinsics file.
constexpr int kMaxMatrixSide = 16;

// What OpenCV 4.6's FileStorage parser cannot survive, found by
// intrinsics_fuzzer, refused before OpenCV sees the file; no valid
// intrinsics file has any of it:
// - a NUL byte (its XML parser dereferences a null pointer on one in the
//   declaration); no text format holds one;
// - XML ending in '=' (an attribute cut off before its value): the same
//   null dereference, e.g. `<?xml version= ` or `<a x=` at the end;
// - YAML with a line of "---" and text after it (`---a: 1`): not a document
//   marker, which needs a space or the end of the line after it; with a later
//   "--" the parser loops for ever.
void RefuseWhatOpenCvCannotParse(const std::string& path) {
  const std::string text = ReadFileToString(path);
  const size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    throw InputError(path, LineOfByte(text, nul), "",
                     "a NUL byte: not a text file (YAML, JSON or XML)");
  }
  const size_t first = text.find_first_not_of(" \t\r\n\xef\xbb\xbf");
  if (first == std::string::npos) return;  // empty: OpenCV says so
  if (text[first] == '<') {
    const size_t last = text.find_last_not_of(" \t\r\n");
    if (text[last] == '=') {
      throw InputError(path, LineOfByte(text, last), "",
                       "the XML ends in an attribute without its value: the file is cut short");
    }
    return;
  }
  if (text[first] == '{') return;  // JSON
  for (size_t line = 0; line < text.size();) {
    if (text.compare(line, 3, "---") == 0 && line + 3 < text.size() &&
        std::string_view(" \t\r\n").find(text[line + 3]) == std::string_view::npos) {
      throw InputError(path, LineOfByte(text, line), "",
                       "'---' followed by text: a YAML document marker needs a space or the end "
                       "of the line after it");
    }
    const size_t next = text.find('\n', line);
    if (next == std::string::npos) break;
    line = next + 1;
  }
}

int ReadPositiveInt(const cv::FileNode& node, const std::string& path, const char* field) {
  if (node.empty() || node.isNone()) throw InputError(path, 0, field, "missing");
  double value = 0.0;
  if (node.isInt()) {
    value = static_cast<int>(node);
  } else if (node.isReal()) {
    value = static_cast<double>(node);
  } else {
    throw InputError(path, 0, field, "must be an integer");
  }
  if (value != std::floor(value) || !(value > 0.0) || value > 1e9) {
    throw InputError(path, 0, field, "must be a positive integer");
  }
  return static_cast<int>(value);
}

// An OpenCV matrix (!!opencv-matrix, or {"type_id": "opencv-matrix"} in JSON),
// or a plain sequence of numbers as people write by hand; returned row-major.
std::vector<double> ReadNumbers(const cv::FileNode& node, const std::string& path,
                                const char* field, int* rows, int* cols) {
  if (node.empty() || node.isNone()) throw InputError(path, 0, field, "missing");
  std::vector<double> values;
  if (node.isSeq()) {
    for (const cv::FileNode element : node) {
      if (!element.isReal() && !element.isInt()) {
        throw InputError(path, 0, field, "sequence holds a value that is not a number");
      }
      values.push_back(static_cast<double>(element));
    }
    *rows = 1;
    *cols = static_cast<int>(values.size());
    return values;
  }
  if (!node.isMap() || node["rows"].empty() || node["cols"].empty() || node["data"].empty()) {
    throw InputError(path, 0, field, "must be an opencv-matrix (rows, cols, dt, data)");
  }
  // An intrinsics matrix is 3x3 or holds at most 14 coefficients; OpenCV
  // would allocate whatever rows x cols says before reading the data.
  const cv::FileNode rows_node = node["rows"], cols_node = node["cols"];
  const auto side = [](const cv::FileNode& n) {
    return n.isInt() || n.isReal() ? static_cast<double>(n) : -1.0;
  };
  const double rows_value = side(rows_node), cols_value = side(cols_node);
  if (!(rows_value >= 0.0 && rows_value <= kMaxMatrixSide && cols_value >= 0.0 &&
        cols_value <= kMaxMatrixSide) ||
      rows_value != std::floor(rows_value) || cols_value != std::floor(cols_value)) {
    throw InputError(
        path, 0, field,
        "rows and cols must be whole numbers from 0 to " + std::to_string(kMaxMatrixSide));
  }
  const int declared_rows = static_cast<int>(rows_value);
  const int declared_cols = static_cast<int>(cols_value);
  const cv::FileNode data = node["data"];
  const std::string dt = node["dt"].isString() ? static_cast<std::string>(node["dt"]) : "";
  const int expected = declared_rows * declared_cols;
  if (dt.size() == 1 && data.isSeq() && static_cast<int>(data.size()) != expected) {
    throw InputError(path, 0, field,
                     "data holds " + std::to_string(data.size()) + " values, rows x cols is " +
                         std::to_string(expected));
  }
  cv::Mat matrix;
  try {
    node >> matrix;
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, field, "not a readable opencv-matrix: " + OpenCvMessage(e));
  }
  if (matrix.channels() != 1 && !matrix.empty()) {
    throw InputError(path, 0, field, "must have one channel");
  }
  if (!matrix.empty()) {
    cv::Mat as_double;
    matrix.convertTo(as_double, CV_64F);
    values.assign(as_double.begin<double>(), as_double.end<double>());
  }
  *rows = matrix.rows;
  *cols = matrix.cols;
  return values;
}

void ReadCameraMatrix(const cv::FileNode& node, const std::string& path, Camera* camera) {
  int rows = 0, cols = 0;
  std::vector<double> k = ReadNumbers(node, path, kMatrixField, &rows, &cols);
  if (k.size() != 9 || (rows != 3 && rows != 1)) {
    throw InputError(path, 0, kMatrixField,
                     "must be 3x3, got " + std::to_string(rows) + "x" + std::to_string(cols));
  }
  for (const double value : k) {
    if (!std::isfinite(value)) throw InputError(path, 0, kMatrixField, "holds a non-finite value");
  }
  if (k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    throw InputError(path, 0, kMatrixField, "must have the form [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  // The projection model (and OpenCV's calibration by default) has no skew.
  if (k[1] != 0.0) throw InputError(path, 0, kMatrixField, "non-zero skew is not supported");
  camera->fx = k[0];
  camera->cx = k[2];
  camera->fy = k[4];
  camera->cy = k[5];
}

void ReadDistortion(const cv::FileNode& node, const std::string& path, Camera* camera) {
  int rows = 0, cols = 0;
  std::vector<double> d = ReadNumbers(node, path, kDistortionField, &rows, &cols);
  if (rows > 1 && cols > 1) {
    throw InputError(
        path, 0, kDistortionField,
        "must be 1xN or Nx1, got " + std::to_string(rows) + "x" + std::to_string(cols));
  }
  // OpenCV's thin-prism and tilt terms (12 or 14 coefficients) are outside the
  // model; they are accepted only when they are all zero, as calibrations
  // without those flags write them.
  if (d.size() == 12 || d.size() == 14) {
    if (std::any_of(d.begin() + 8, d.end(), [](double value) { return value != 0.0; })) {
      throw InputError(path, 0, kDistortionField,
                       "thin-prism and tilt coefficients (beyond the 8th) are not supported");
    }
    d.resize(8);
  }
  if (!d.empty() && d.size() != 4 && d.size() != 5 && d.size() != 8) {
    throw InputError(path, 0, kDistortionField,
                     "must hold 4, 5 or 8 coefficients, got " + std::to_string(d.size()));
  }
  camera->distortion = std::move(d);
}

// Camera::Check names the struct's members; a file's reader should name the
// file's fields instead.
const char* FileField(const std::string& camera_field) {
  if (camera_field == "width") return kWidthField;
  if (camera_field == "height") return kHeightField;
  if (camera_field == "distortion") return kDistortionField;
  return kMatrixField;
}

Camera ReadCamera(const cv::FileStorage& storage, const std::string& path) {
  const cv::FileNode root = storage.root();
  if (!root.isMap()) throw InputError(path, 0, "", "the top level must be a map of fields");
  Camera camera;
  camera.source = IntrinsicsSource::kFile;
  camera.width = ReadPositiveInt(root[kWidthField], path, kWidthField);
  camera.height = ReadPositiveInt(root[kHeightField], path, kHeightField);
  ReadCameraMatrix(root[kMatrixField], path, &camera);
  ReadDistortion(root[kDistortionField], path, &camera);
  try {
    camera.Check(path);
  } catch (const InputError& e) {
    throw InputError(path, 0, FileField(e.field()), e.field() + " " + e.message());
  }
  return camera;
}

int FormatFromExtension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  std::string extension;
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
    extension = path.substr(dot + 1);
  }
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == "yml" || extension == "yaml") return cv::FileStorage::FORMAT_YAML;
  if (extension == "json") return cv::FileStorage::FORMAT_JSON;
  if (extension == "xml") return cv::FileStorage::FORMAT_XML;
  throw IoError(path, "unknown intrinsics format: use .yml, .yaml, .json or .xml");
}

}  // namespace

Camera ReadIntrinsics(const std::string& path) {
  // FileStorage says only "not opened" for a missing file; look first so that
  // an I/O problem is told apart from a malformed file.
  if (!std::ifstream(path, std::ios::binary).is_open()) {
    throw IoError(path, "cannot open intrinsics file");
  }
  if (std::filesystem::is_directory(path))
    throw IoError(path, "is a folder, not an intrinsics file");
  RefuseWhatOpenCvCannotParse(path);
  try {
    cv::FileStorage storage(path, cv::FileStorage::READ);
    if (!storage.isOpened()) {
      throw InputError(path, 0, "", "not an OpenCV FileStorage file (YAML, JSON or XML)");
    }
    return ReadCamera(storage, path);
  } catch (const cv::Exception& e) {
    ThrowParseError(path, e);
  } catch (const InputError&) {
    throw;
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    // OpenCV's parser lets std::length_error out of some broken YAML
    // (found by intrinsics_fuzzer): still a file it cannot read.
    throw InputError(path, 0, "", std::string("OpenCV cannot read it: ") + e.what());
  }
}

void WriteIntrinsics(const std::string& path, const Camera& camera) {
  camera.Check(path);
  const int format = FormatFromExtension(path);
  std::string contents;
  try {
    cv::FileStorage storage("", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | format);
    storage << kWidthField << camera.width;
    storage << kHeightField << camera.height;
    const Eigen::Matrix3d k = camera.CalibrationMatrix();
    cv::Mat matrix(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) matrix.at<double>(r, c) = k(r, c);
    }
    storage << kMatrixField << matrix;
    // No coefficients are written as an empty matrix, which OpenCV reads back
    // as empty (and its functions take as no distortion), so reading returns
    // exactly the camera written.
    cv::Mat distortion;
    if (!camera.distortion.empty()) {
      distortion = cv::Mat(camera.distortion, true).reshape(1, 1);
    }
    storage << kDistortionField << distortion;
    contents = storage.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw IoError(path, "cannot format intrinsics: " + OpenCvMessage(e));
  }
  WriteFileAtomically(path, contents);
}

}  // namespace bimodal
