// Textures of the simulated city. Facades are crops of real photographs
// (Debian's opencv-doc examples) with colour changes, windows, doors, shop
// signs and house numbers painted over them, so that every facade carries
// features of its own; without photographs a procedural plaster or brick base
// is used instead. Objects (cars, poles, trees, people) and the ground are
// procedural. Everything is drawn from the given Random: same seed, same texels.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/util/random.h"
#include "tools/sim/scene.h"

namespace bimodal {

struct PhotoLibrary {
  std::vector<cv::Mat> photos;  // 8UC3 BGR
  std::vector<std::string> names;
};

// The photographs of `folder` that make good facade material (a fixed list;
// missing or unreadable files are skipped). An empty folder name gives an
// empty library.
PhotoLibrary LoadPhotoLibrary(const std::string& folder);

// A facade of width_px x height_px texels, texel_size_m per texel (windows and
// doors are sized in metres). `with_shop` puts a shop front and sign on the
// ground floor.
Texture MakeFacadeTexture(const PhotoLibrary& library, int width_px, int height_px,
                          double texel_size_m, bool with_shop, Random& random);
// Asphalt with a dashed centre line along the texture's width.
Texture MakeGroundTexture(int width_px, int height_px, Random& random);
// A car's side, end or roof; the body colour is chosen by the caller so that
// the faces of one car agree.
enum class CarFace { kSide, kEnd, kRoof };
Texture MakeCarTexture(CarFace face, const cv::Scalar& body_bgr, Random& random);
cv::Scalar RandomCarColour(Random& random);
Texture MakePoleTexture(Random& random);
Texture MakeTreeTexture(Random& random);    // with alpha
Texture MakePersonTexture(Random& random);  // with alpha; a standing figure

}  // namespace bimodal
