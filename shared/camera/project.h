// Projection of a point in the camera frame to pixels, templated for cost
// functions: the model of Camera::Project (camera.h) for T = double or a
// ceres::Jet, so that bundle adjustment, triangulation and absolute pose
// differentiate one definition of it.
#pragma once

#include "shared/camera/camera.h"

namespace bimodal {

// point_in_cam (x, y, z) -> normalized (x/z, y/z) -> distorted (OpenCV's
// model, DistortNormalized) -> pixel (fx xd + cx, fy yd + cy).
// `k`: the 8 coefficients k1 k2 p1 p2 k3 k4 k5 k6 (missing ones zero), or
// nullptr for none. The intrinsics have a type of their own: T when they are
// parameters (refined), double when held, which spares a Jet the derivative
// arithmetic of constants. z must be positive; not checked, as the callers
// that reject points behind the camera do so before projecting.
template <typename T, typename Intrinsic>
void ProjectToPixel(const T* point_in_cam, const Intrinsic& fx, const Intrinsic& fy,
                    const Intrinsic& cx, const Intrinsic& cy, const T* k, T* pixel) {
  const T x = point_in_cam[0] / point_in_cam[2];
  const T y = point_in_cam[1] / point_in_cam[2];
  T xd = x;
  T yd = y;
  if (k != nullptr) DistortNormalized(k, x, y, &xd, &yd);
  pixel[0] = fx * xd + cx;
  pixel[1] = fy * yd + cy;
}

}  // namespace bimodal
