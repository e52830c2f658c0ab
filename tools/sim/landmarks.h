// Ground-truth landmarks of a simulated scene: corners of the facade
// textures (the points a feature detector is likely to find), placed exactly
// on their quads, and their observations in rendered views: the truth model
// the mapper's reconstruction and the localizer's 2D-3D matches are measured
// against.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/camera/camera.h"
#include "shared/geometry/rigid3.h"
#include "tools/sim/render.h"
#include "tools/sim/scene.h"

namespace bimodal {

struct TruthLandmark {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world (ENU), on the quad
  int quad = 0;                                        // index into scene.quads
  std::array<uint8_t, 3> rgb = {0, 0, 0};
};

struct TruthLandmarkOptions {
  double per_square_metre = 0.5;  // most corners kept per m^2 of facade
  double min_spacing_m = 0.3;     // between corners of one facade
  double quality = 0.01;          // cv::goodFeaturesToTrack's, relative to the best corner
};

// Shi-Tomasi corners of every facade quad's texture, in quad order.
// Deterministic.
std::vector<TruthLandmark> FacadeLandmarks(const Scene& scene, const TruthLandmarkOptions& options);

struct LandmarkObservation {
  int landmark = 0;  // index into the landmarks
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

// The landmarks `view` shows: in front of the camera, projecting inside the
// image onto a pixel where the view shows the landmark's own quad at its
// depth (within 1%), so hidden and occluded ones are left out. Pixels are
// the exact projections.
std::vector<LandmarkObservation> ObserveLandmarks(const std::vector<TruthLandmark>& landmarks,
                                                  const Camera& camera,
                                                  const Rigid3d& cam_from_world,
                                                  const RenderedView& view);

}  // namespace bimodal
