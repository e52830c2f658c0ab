// The reference sequence, one frame at a time: a video file through OpenCV's
// FFmpeg backend, or a folder of images in name order. Frames are decoded
// as they are asked for (never the whole video in memory).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "shared/camera/exif.h"

namespace bimodal {

struct Frame {
  int index = 0;        // 0-based, in sequence order
  std::string name;     // image file name, or "frame-<index>" for a video
  std::string path;     // folder: the image file; video: empty
  double time_s = 0.0;  // video: its timestamp; folder: the index (no time known)
  cv::Mat image;        // 8-bit BGR
};

class FrameSource {
 public:
  // A video file or a folder (.jpg, .jpeg, .png, .bmp, .tif, .tiff, any
  // case). Throws IoError if the path cannot be opened, InputError naming it
  // if a folder holds no images or a video's frames have more than
  // `max_image_pixels` pixels.
  explicit FrameSource(const std::string& path, int64_t max_image_pixels = kDefaultMaxImagePixels);

  // The next frame, or false at the end. A folder image that cannot be
  // decoded, is a JPEG cut short or has more than `max_image_pixels` pixels
  // (refused from its header, before decoding), and a video with no
  // decodable frame at all, throw InputError naming the file.
  bool Next(Frame* frame);

  bool is_video() const { return is_video_; }
  const std::string& path() const { return path_; }
  // Frames in the folder, or the video container's count (an estimate; 0
  // when unknown). For progress only.
  int ExpectedFrames() const;

 private:
  std::string path_;
  int64_t max_image_pixels_;
  bool is_video_ = false;
  std::vector<std::string> images_;  // folder: file paths in name order
  cv::VideoCapture capture_;
  int next_ = 0;
};

}  // namespace bimodal
