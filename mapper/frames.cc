#include "mapper/frames.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "shared/camera/exif.h"
#include "shared/util/error.h"

namespace bimodal {
namespace {

namespace fs = std::filesystem;

bool IsImageFile(const fs::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".jpg" || extension == ".jpeg" || extension == ".png" ||
         extension == ".bmp" || extension == ".tif" || extension == ".tiff";
}

}  // namespace

FrameSource::FrameSource(const std::string& path, int64_t max_image_pixels)
    : path_(path), max_image_pixels_(max_image_pixels) {
  std::error_code error;
  if (fs::is_directory(path, error)) {
    for (const auto& entry : fs::directory_iterator(path, error)) {
      if (entry.is_regular_file() && IsImageFile(entry.path())) {
        images_.push_back(entry.path().string());
      }
    }
    if (error) throw IoError(path, "cannot list the folder: " + error.message());
    std::sort(images_.begin(), images_.end());
    if (images_.empty()) {
      throw InputError(path, 0, "frames", "the folder holds no images (.jpg, .png, .bmp, .tif)");
    }
    return;
  }
  if (!fs::is_regular_file(path, error)) throw IoError(path, "no such video file or folder");
  is_video_ = true;
  if (!capture_.open(path, cv::CAP_FFMPEG)) {
    throw IoError(path, "cannot open as a video (OpenCV's FFmpeg backend)");
  }
  CheckImagePixels(path, static_cast<int64_t>(capture_.get(cv::CAP_PROP_FRAME_WIDTH)),
                   static_cast<int64_t>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT)),
                   max_image_pixels_);
}

int FrameSource::ExpectedFrames() const {
  if (!is_video_) return static_cast<int>(images_.size());
  const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
  return count > 0 ? static_cast<int>(count) : 0;
}

bool FrameSource::Next(Frame* frame) {
  if (!is_video_) {
    if (next_ >= static_cast<int>(images_.size())) return false;
    const std::string& file = images_[static_cast<size_t>(next_)];
    // As stored: the EXIF orientation is not applied, so that the pixels
    // agree with the EXIF intrinsics (which describe the stored image).
    CheckImageHeaderPixels(file, max_image_pixels_);
    CheckJpegComplete(file);
    frame->image = cv::imread(file, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
    if (frame->image.empty()) throw InputError(file, 0, "image", "cannot be decoded");
    CheckImagePixels(file, frame->image.cols, frame->image.rows, max_image_pixels_);
    frame->index = next_;
    frame->name = fs::path(file).filename().string();
    frame->path = file;
    frame->time_s = next_;
    ++next_;
    return true;
  }
  cv::Mat image;
  if (!capture_.read(image) || image.empty()) {
    if (next_ == 0) throw InputError(path_, 0, "frames", "the video has no decodable frame");
    return false;
  }
  // After read(), the FFmpeg backend's position is the frame just decoded
  // (before it, the previous frame's).
  const double time_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
  frame->image = image;
  frame->index = next_;
  frame->name = "frame-" + std::to_string(next_);
  frame->path.clear();
  frame->time_s = time_ms / 1000.0;
  ++next_;
  return true;
}

}  // namespace bimodal
