// Ray casting against the scene's quads: the reference the renderer is tested
// against, and the visibility test for simulated landmarks.
#include "tools/sim/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "shared/util/error.h"

namespace bimodal {
namespace {

// The hit of the ray origin + distance * unit with `quad` nearer than
// `max_distance`, if the texel hit there is opaque.
std::optional<RayHit> IntersectQuad(const TexturedQuad& quad, const Texture& texture,
                                    const Eigen::Vector3d& origin, const Eigen::Vector3d& unit,
                                    double max_distance) {
  const Eigen::Vector3d normal = quad.u_axis.cross(quad.v_axis);
  const double cosine = normal.dot(unit);
  if (!(std::abs(cosine) > 1e-12 * normal.norm())) return std::nullopt;  // parallel
  const double distance = normal.dot(quad.corner - origin) / cosine;
  if (!(distance > 0.0 && distance < max_distance)) return std::nullopt;
  // (a, b) with hit - corner = a u + b v, by the normal equations of the
  // 2 x 2 system (u and v need not be orthogonal).
  const Eigen::Vector3d offset = origin + distance * unit - quad.corner;
  const double uu = quad.u_axis.squaredNorm(), vv = quad.v_axis.squaredNorm();
  const double uv = quad.u_axis.dot(quad.v_axis);
  const double determinant = uu * vv - uv * uv;
  const double a = (vv * quad.u_axis.dot(offset) - uv * quad.v_axis.dot(offset)) / determinant;
  const double b = (uu * quad.v_axis.dot(offset) - uv * quad.u_axis.dot(offset)) / determinant;
  if (!(a >= 0.0 && a <= 1.0 && b >= 0.0 && b <= 1.0)) return std::nullopt;
  const int width = texture.image.cols, height = texture.image.rows;
  if (!texture.alpha.empty()) {
    // The level-0 texel whose area holds the hit.
    const int s = std::clamp(static_cast<int>(std::floor(a * width)), 0, width - 1);
    const int t = std::clamp(static_cast<int>(std::floor(b * height)), 0, height - 1);
    if (texture.alpha.at<uchar>(t, s) < 128) return std::nullopt;
  }
  RayHit hit;
  hit.distance = distance;
  hit.texel = {a * width - 0.5, b * height - 0.5};
  return hit;
}

const Texture& TextureOf(const Scene& scene, const TexturedQuad& quad, size_t index) {
  if (quad.texture < 0 || quad.texture >= static_cast<int>(scene.textures.size())) {
    throw InputError("scene", 0, "quad " + std::to_string(index) + " texture",
                     "no texture " + std::to_string(quad.texture));
  }
  return scene.textures[quad.texture];
}

}  // namespace

std::optional<RayHit> CastRay(const Scene& scene, const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& direction,
                              const std::vector<TexturedQuad>* extra_quads) {
  const double length = direction.norm();
  if (!(length > 0.0) || !std::isfinite(length)) return std::nullopt;
  const Eigen::Vector3d unit = direction / length;
  std::optional<RayHit> nearest;
  const size_t count = scene.quads.size() + (extra_quads ? extra_quads->size() : 0);
  for (size_t i = 0; i < count; ++i) {
    const TexturedQuad& quad =
        i < scene.quads.size() ? scene.quads[i] : (*extra_quads)[i - scene.quads.size()];
    // Strictly nearer: of equally distant hits the lower index wins, as in Render.
    const double max_distance =
        nearest ? nearest->distance : std::numeric_limits<double>::infinity();
    std::optional<RayHit> hit =
        IntersectQuad(quad, TextureOf(scene, quad, i), origin, unit, max_distance);
    if (hit) {
      hit->quad = static_cast<int>(i);
      nearest = hit;
    }
  }
  return nearest;
}

bool IsPointVisible(const Scene& scene, const Camera& camera, const Rigid3d& cam_from_world,
                    const Eigen::Vector3d& point_in_world, double tolerance_m,
                    const std::vector<TexturedQuad>* extra_quads) {
  const Eigen::Vector3d point_in_cam = cam_from_world * point_in_world;
  if (!(point_in_cam.z() > 0.0)) return false;
  const Eigen::Vector2d normalized = point_in_cam.head<2>() / point_in_cam.z();
  const Eigen::Vector2d pixel = camera.NormalizedToPixel(normalized);
  if (!(pixel.x() >= -0.5 && pixel.x() < camera.width - 0.5 && pixel.y() >= -0.5 &&
        pixel.y() < camera.height - 0.5)) {
    return false;
  }
  // Far outside the field of view a strong distortion folds back, mapping
  // points there into the image; such a point is not seen at that pixel.
  if (camera.HasDistortion() &&
      (camera.PixelToNormalized(pixel) - normalized).norm() > 1e-6 * (1.0 + normalized.norm())) {
    return false;
  }
  const Eigen::Vector3d centre = CameraCenterInWorld(cam_from_world);
  const Eigen::Vector3d direction = point_in_world - centre;
  const std::optional<RayHit> hit = CastRay(scene, centre, direction, extra_quads);
  return hit && std::abs(hit->distance - direction.norm()) <= tolerance_m;
}

}  // namespace bimodal
