#include "localizer/debug_image.h"

#include <filesystem>
#include <map>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/util/error.h"
#include "shared/util/file.h"

namespace bimodal {
namespace {

cv::Mat ScaledTo(const cv::Mat& image, int height, double* scale) {
  *scale = static_cast<double>(height) / image.rows;
  cv::Mat out;
  cv::resize(image, out,
             cv::Size(std::max(1, static_cast<int>(std::lround(image.cols * *scale))), height), 0,
             0, cv::INTER_AREA);
  return out;
}

}  // namespace

cv::Mat DrawVisionDebug(const Map& map, const Shot& shot, const VisionResult& result,
                        const std::string& frames_folder, int height) {
  double shot_scale = 1.0;
  const cv::Mat left = ScaledTo(shot.image, height, &shot_scale);
  const KeyFrame* key = nullptr;
  if (!result.places.empty()) key = &map.key_frames[result.places.front().key_frames.front()];
  cv::Mat key_image;
  if (key && !frames_folder.empty()) {
    const std::filesystem::path path = std::filesystem::path(frames_folder) / key->name;
    if (std::filesystem::is_regular_file(path)) {
      key_image = cv::imread(path.string(), cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
    }
  }
  const Camera* camera = nullptr;
  if (key) {
    const MapCamera* found = map.FindCamera(key->camera_id);
    if (found) camera = &found->camera;
  }
  if (key_image.empty()) {
    const int w = camera ? camera->width : shot.image.cols;
    const int h = camera ? camera->height : shot.image.rows;
    key_image = cv::Mat(h, w, CV_8UC3, cv::Scalar(96, 96, 96));
    if (key) {
      for (const Keypoint& k : key->keypoints) {
        cv::circle(key_image, cv::Point2f(k.x, k.y), std::max(1, w / 400),
                   cv::Scalar(160, 160, 160), cv::FILLED);
      }
    }
  }
  double key_scale = 1.0;
  const cv::Mat right = ScaledTo(key_image, height, &key_scale);
  cv::Mat picture;
  cv::hconcat(left, right, picture);
  for (const Keypoint& k : result.shot_keypoints) {
    cv::circle(
        picture,
        cv::Point2f(static_cast<float>(k.x * shot_scale), static_cast<float>(k.y * shot_scale)), 2,
        cv::Scalar(180, 180, 180), cv::FILLED);
  }
  if (key) {
    std::map<uint64_t, uint32_t> keypoint_of_landmark;
    for (size_t i = 0; i < key->landmark_ids.size(); ++i) {
      if (key->landmark_ids[i] != kNoLandmark) {
        keypoint_of_landmark[key->landmark_ids[i]] = static_cast<uint32_t>(i);
      }
    }
    const auto offset = static_cast<float>(left.cols);
    for (const auto& [feature, landmark] : result.inlier_matches) {
      const Keypoint& a = result.shot_keypoints[static_cast<size_t>(feature)];
      const cv::Point2f pa(static_cast<float>(a.x * shot_scale),
                           static_cast<float>(a.y * shot_scale));
      cv::circle(picture, pa, 3, cv::Scalar(0, 200, 0), cv::FILLED);
      const auto found = keypoint_of_landmark.find(map.landmarks[landmark].landmark_id);
      if (found == keypoint_of_landmark.end()) continue;
      const Keypoint& b = key->keypoints[found->second];
      const cv::Point2f pb(offset + static_cast<float>(b.x * key_scale),
                           static_cast<float>(b.y * key_scale));
      cv::line(picture, pa, pb, cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
      cv::circle(picture, pb, 3, cv::Scalar(0, 200, 0), cv::FILLED);
    }
  }
  const std::string caption = (result.accepted ? "accepted: " : "rejected: ") + result.reason +
                              (key ? "  |  key frame " + key->name : std::string());
  cv::putText(picture, caption, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(picture, caption, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6,
              result.accepted ? cv::Scalar(80, 255, 80) : cv::Scalar(80, 80, 255), 1, cv::LINE_AA);
  return picture;
}

void WritePng(const std::string& path, const cv::Mat& picture) {
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", picture, png)) throw IoError(path, "cannot encode the picture");
  WriteFileAtomically(path,
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace bimodal
