// Query shots: phone photos taken from poses the reference video never had
// (anywhere across the street, other headings, heights and zoom), some with
// people or passing cars in front and some under other lighting, as in the
// paper's failure cases.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "shared/camera/camera.h"
#include "shared/geometry/rigid3.h"
#include "shared/util/random.h"
#include "tools/sim/city.h"
#include "tools/sim/options.h"
#include "tools/sim/render.h"

namespace bimodal {

struct ShotPose {
  Camera camera;  // the phone camera at this shot's zoom
  Rigid3d cam_from_world;
  double zoom = 1.0;
  double facade_share = 0.0;  // of the sampled rays that hit a facade far enough away
};

// A pose on the streets looking at a facade across or along the street.
// With `position` set (a track's phone), only the orientation is drawn.
// Tries until `min_facade_share` of a grid of rays hits facades at least
// `min_facade_distance_m` away (at most 50 times; then the best pose found).
ShotPose SampleShotPose(const City& city, const ShotOptions& options, const Camera& base_camera,
                        const std::optional<Eigen::Vector2d>& position, Random& random);

// Textures for occluders, added to the scene once so that shots can be
// rendered concurrently against a constant scene.
struct OccluderTextures {
  std::vector<int> people;
  std::vector<BoxTextures> vehicles;
};
OccluderTextures AddOccluderTextures(Scene& scene, Random& random);

// People and cars placed between the camera and what it looks at, until the
// fraction of the image they cover (measured on a quarter-size render) falls
// in [occluded_fraction_min, occluded_fraction_max] (at most 20 tries; then
// the closest).
std::vector<TexturedQuad> PlaceOccluders(const City& city, const OccluderTextures& textures,
                                         const ShotPose& pose, const ShotOptions& options,
                                         Random& random);

// The share of `view`'s pixels showing a quad with index >= `first_extra`.
double OccludedFraction(const RenderedView& view, int first_extra);

}  // namespace bimodal
