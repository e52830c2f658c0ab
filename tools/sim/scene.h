// The simulator's world: textured planar quads (facades, ground, cars, poles,
// trees, people) in a local ENU frame (x east, y north, z up, metres) about a
// geodetic origin. Everything the renderer draws and the ray caster hits is a
// quad; a box is five or six of them.
//
// Texture convention (the same as the camera's pixel convention): texel (s, t)
// has its centre at integer coordinates, so the texture's area spans
// [-0.5, width - 0.5] x [-0.5, height - 0.5]. A quad maps it onto the world as
//   X(s, t) = corner + (s + 0.5) / width * u_axis + (t + 0.5) / height * v_axis,
// so `corner` is the world point at the outer corner of texel (0, 0), `u_axis`
// spans the texture's width (left to right) and `v_axis` its height (top to
// bottom). For an upright facade seen from the front, v_axis points down.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "shared/geodesy/geodesy.h"

namespace bimodal {

struct Texture {
  std::string name;  // where it came from, e.g. "building.jpg#3" or "procedural:brick#7"
  cv::Mat image;     // 8UC3 BGR
  cv::Mat alpha;     // 8UC1 (0 transparent, 255 opaque), or empty when fully opaque
  // Image pyramid for minification: levels[0] is `image`, each next level is
  // the previous filtered by the binomial [1 3 3 1] / 8 and halved (not
  // cv::pyrDown, whose odd kernel centres texel i on 2 i instead)
  // (alpha_levels likewise when alpha is set). Filled by BuildMipmaps; the
  // renderer maps level-k texel i back to level-0 coordinate
  // (i + 0.5) * 2^k - 0.5.
  std::vector<cv::Mat> levels;
  std::vector<cv::Mat> alpha_levels;
};

// Fills texture.levels (and alpha_levels) down to about 8 x 8 texels.
void BuildMipmaps(Texture& texture);

enum class SurfaceKind : uint8_t {
  kFacade,
  kGround,
  kCar,  // parked: part of the static scene the reference video sees
  kPole,
  kTree,
  kPerson,   // occluder placed in query shots only
  kVehicle,  // moving car: occluder placed in query shots only
};
const char* SurfaceKindName(SurfaceKind kind);
// Whether the kind is a transient occluder (people, moving vehicles).
bool IsOccluder(SurfaceKind kind);

struct TexturedQuad {
  Eigen::Vector3d corner = Eigen::Vector3d::Zero();    // world point at texel (-0.5, -0.5)
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();   // spans the texture width
  Eigen::Vector3d v_axis = -Eigen::Vector3d::UnitZ();  // spans the texture height
  int texture = 0;                                     // index into Scene::textures
  SurfaceKind kind = SurfaceKind::kFacade;
  int object_id = 0;  // quads of one object (a box, a facade) share an id

  // World point of texture coordinate (s, t) (texel centres at integers).
  Eigen::Vector3d PointAtTexel(double s, double t, const Texture& quad_texture) const {
    return corner + (s + 0.5) / quad_texture.image.cols * u_axis +
           (t + 0.5) / quad_texture.image.rows * v_axis;
  }
};

struct Scene {
  Geodetic origin;  // of the ENU frame
  std::vector<Texture> textures;
  std::vector<TexturedQuad> quads;   // static: what the reference video sees
  cv::Vec3b sky_bgr{235, 206, 170};  // background where no quad is hit
};

}  // namespace bimodal
