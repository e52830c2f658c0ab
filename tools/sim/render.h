// Rendering of a scene of textured quads through a camera with OpenCV
// distortion: perspective-correct texture mapping (one homography per quad,
// mipmapped), a depth buffer for occlusion, then distortion by remapping,
// exposure change, blur and sensor noise. CPU only (OpenCV warps).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "shared/camera/camera.h"
#include "shared/geometry/rigid3.h"
#include "tools/sim/scene.h"

namespace bimodal {

struct RenderOptions {
  double max_distance_m = 400.0;  // quads entirely further away are skipped
  double near_m = 0.05;           // near clipping plane
  // Photometric effects, applied in this order after distortion.
  double exposure_gain = 1.0;   // multiplies linear intensity
  double gamma = 1.0;           // output = 255 * (gain * input / 255)^(1/gamma)
  double blur_sigma_px = 0.0;   // Gaussian (optics, defocus)
  double motion_blur_px = 0.0;  // horizontal box blur length (camera motion)
  double noise_sigma = 0.0;     // Gaussian sensor noise, grey levels (8-bit)
  uint64_t noise_seed = 0;      // seeds the noise: same seed, same image
};

struct RenderedView {
  cv::Mat image;    // 8UC3 BGR, camera.width x camera.height
  cv::Mat surface;  // 32SC1: index of the quad seen at each pixel, -1 for sky;
                    // indices >= scene.quads.size() refer to `extra_quads`
  cv::Mat depth;    // 32FC1: z in the camera frame (metres), +inf for sky
};

// Renders `scene.quads` and, when given, `extra_quads` (e.g. a shot's
// occluders; their textures also index scene.textures). Textures must have
// their mipmaps built. Deterministic: the same inputs give the same bytes.
RenderedView Render(const Scene& scene, const Camera& camera, const Rigid3d& cam_from_world,
                    const RenderOptions& options,
                    const std::vector<TexturedQuad>* extra_quads = nullptr);

struct RayHit {
  int quad = -1;                                    // as in RenderedView::surface
  double distance = 0;                              // along the ray, metres
  Eigen::Vector2d texel = Eigen::Vector2d::Zero();  // texture coordinate hit
};

// The first quad (opaque at the texel hit) along the ray from `origin` in
// direction `direction` (need not be unit), or nullopt.
std::optional<RayHit> CastRay(const Scene& scene, const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& direction,
                              const std::vector<TexturedQuad>* extra_quads = nullptr);

// Whether `point_in_world` is seen by the camera: in front, inside the image,
// and the first hit of the ray from the camera centre is within `tolerance_m`
// of the point.
bool IsPointVisible(const Scene& scene, const Camera& camera, const Rigid3d& cam_from_world,
                    const Eigen::Vector3d& point_in_world, double tolerance_m = 0.01,
                    const std::vector<TexturedQuad>* extra_quads = nullptr);

}  // namespace bimodal
