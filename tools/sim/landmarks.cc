#include "tools/sim/landmarks.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace bimodal {

std::vector<TruthLandmark> FacadeLandmarks(const Scene& scene,
                                           const TruthLandmarkOptions& options) {
  std::vector<TruthLandmark> landmarks;
  for (size_t q = 0; q < scene.quads.size(); ++q) {
    const TexturedQuad& quad = scene.quads[q];
    if (quad.kind != SurfaceKind::kFacade) continue;
    const Texture& texture = scene.textures[static_cast<size_t>(quad.texture)];
    const double area_m2 = quad.u_axis.cross(quad.v_axis).norm();
    const int wanted = static_cast<int>(std::floor(area_m2 * options.per_square_metre));
    if (wanted < 1) continue;
    const double texel_m = quad.u_axis.norm() / texture.image.cols;
    cv::Mat grey;
    cv::cvtColor(texture.image, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(grey, corners, wanted, options.quality,
                            std::max(1.0, options.min_spacing_m / texel_m));
    for (const cv::Point2f& corner : corners) {
      TruthLandmark landmark;
      landmark.position = quad.PointAtTexel(corner.x, corner.y, texture);
      landmark.quad = static_cast<int>(q);
      const cv::Vec3b bgr = texture.image.at<cv::Vec3b>(
          std::clamp(static_cast<int>(std::lround(corner.y)), 0, texture.image.rows - 1),
          std::clamp(static_cast<int>(std::lround(corner.x)), 0, texture.image.cols - 1));
      landmark.rgb = {bgr[2], bgr[1], bgr[0]};
      landmarks.push_back(landmark);
    }
  }
  return landmarks;
}

std::vector<LandmarkObservation> ObserveLandmarks(const std::vector<TruthLandmark>& landmarks,
                                                  const Camera& camera,
                                                  const Rigid3d& cam_from_world,
                                                  const RenderedView& view) {
  constexpr double kDepthTolerance = 0.01;  // relative
  std::vector<LandmarkObservation> observations;
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const Eigen::Vector3d point = cam_from_world * landmarks[i].position;
    if (!(point.z() > 0.0)) continue;
    const Eigen::Vector2d normalized = point.head<2>() / point.z();
    const Eigen::Vector2d pixel = camera.NormalizedToPixel(normalized);
    const int x = static_cast<int>(std::lround(pixel.x()));
    const int y = static_cast<int>(std::lround(pixel.y()));
    if (x < 0 || y < 0 || x >= camera.width || y >= camera.height) continue;
    if (view.surface.at<int>(y, x) != landmarks[i].quad) continue;
    if (std::abs(view.depth.at<float>(y, x) - point.z()) > kDepthTolerance * point.z()) continue;
    // Far outside the field of view a strong distortion folds back, mapping
    // points there into the image (as in IsPointVisible).
    if (camera.HasDistortion() &&
        (camera.PixelToNormalized(pixel) - normalized).norm() > 1e-6 * (1.0 + normalized.norm())) {
      continue;
    }
    observations.push_back({static_cast<int>(i), pixel});
  }
  return observations;
}

}  // namespace bimodal
