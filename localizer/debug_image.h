// The vision debug picture (like the paper's figure 3): the shot on the left,
// the best place's first key frame on the right, lines joining the inlier
// 2D-3D matches through the key frame's own observation of each landmark
// (green), the shot's other features as grey dots. Without the key frame's
// image (`frames_folder` empty or without that name) the right panel is
// grey, with the key frame's keypoints where the image would be.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "localizer/shot.h"
#include "localizer/vision.h"

namespace bimodal {

// Both panels scaled to `height` pixels high.
cv::Mat DrawVisionDebug(const Map& map, const Shot& shot, const VisionResult& result,
                        const std::string& frames_folder, int height = 720);

// PNG, written atomically; throws IoError.
void WritePng(const std::string& path, const cv::Mat& picture);

}  // namespace bimodal
