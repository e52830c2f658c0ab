#include "shared/estimators/triangulation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ceres/jet.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "shared/camera/project.h"
#include "shared/util/error.h"

namespace bimodal {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// Below this spread of the camera centres (relative to their distance from the
// origin, and at least 1e-12 absolute) the centres count as one point.
constexpr double kCoincidentCentresTolerance = 1e-12;
// A homogeneous solution with |w| below this (unit 4-vector, centred and
// scaled world) is a point at infinity: ~1e12 times the baseline away.
constexpr double kInfinityTolerance = 1e-12;

void CheckSizes(size_t cameras, size_t poses, size_t pixels, const char* function) {
  if (cameras != poses || poses != pixels) {
    throw std::invalid_argument(std::string(function) + ": " + std::to_string(cameras) +
                                " cameras, " + std::to_string(poses) + " poses and " +
                                std::to_string(pixels) + " pixels differ in number");
  }
}

bool AllFinite(const Rigid3d& pose) {
  return pose.rotation.coeffs().allFinite() && pose.translation.allFinite();
}

// The pixel residual projection(cam_from_world * X) - pixel of one view, for
// T = double or a ceres::Jet (then the derivatives are those of the residual
// with respect to X). False when the point is not in front (z <= 0).
template <typename T>
bool PixelResidual(const Camera& camera, const Eigen::Matrix3d& rotation,
                   const Eigen::Vector3d& translation, const Eigen::Vector2d& pixel, const T* point,
                   T* residual) {
  T in_cam[3];
  for (int r = 0; r < 3; ++r) {
    in_cam[r] = rotation(r, 0) * point[0] + rotation(r, 1) * point[1] + rotation(r, 2) * point[2] +
                translation(r);
  }
  if (!(in_cam[2] > T(0.0))) return false;
  std::array<T, 8> k;
  const T* coefficients = nullptr;
  if (!camera.distortion.empty()) {
    k.fill(T(0.0));
    for (size_t i = 0; i < camera.distortion.size() && i < k.size(); ++i) {
      k[i] = T(camera.distortion[i]);
    }
    coefficients = k.data();
  }
  T projected[2];
  ProjectToPixel(in_cam, camera.fx, camera.fy, camera.cx, camera.cy, coefficients, projected);
  residual[0] = projected[0] - pixel.x();
  residual[1] = projected[1] - pixel.y();
  return true;
}

// Sum of squared pixel residuals; +infinity if the point is behind a view.
double ReprojectionCost(const std::vector<const Camera*>& cameras,
                        const std::vector<Rigid3d>& cam_from_world,
                        const std::vector<Eigen::Vector2d>& pixels, const Eigen::Vector3d& point) {
  double cost = 0.0;
  for (size_t i = 0; i < cameras.size(); ++i) {
    double residual[2];
    if (!PixelResidual(*cameras[i], cam_from_world[i].rotation.toRotationMatrix(),
                       cam_from_world[i].translation, pixels[i], point.data(), residual)) {
      return std::numeric_limits<double>::infinity();
    }
    cost += residual[0] * residual[0] + residual[1] * residual[1];
  }
  return cost;
}

// Gauss-Newton normal equations J^T J and J^T r over the views, with the exact
// Jacobian from forward-mode differentiation. False if a view sees the point
// behind it.
bool NormalEquations(const std::vector<const Camera*>& cameras,
                     const std::vector<Rigid3d>& cam_from_world,
                     const std::vector<Eigen::Vector2d>& pixels, const Eigen::Vector3d& point,
                     Eigen::Matrix3d* jtj, Eigen::Vector3d* jtr) {
  using Jet = ceres::Jet<double, 3>;
  const Jet point_jet[3] = {Jet(point.x(), 0), Jet(point.y(), 1), Jet(point.z(), 2)};
  jtj->setZero();
  jtr->setZero();
  for (size_t i = 0; i < cameras.size(); ++i) {
    Jet residual[2];
    if (!PixelResidual(*cameras[i], cam_from_world[i].rotation.toRotationMatrix(),
                       cam_from_world[i].translation, pixels[i], point_jet, residual)) {
      return false;
    }
    for (const Jet& r : residual) {
      *jtj += r.v * r.v.transpose();
      *jtr += r.v * r.a;
    }
  }
  return jtj->allFinite() && jtr->allFinite();
}

}  // namespace

std::optional<Eigen::Vector3d> TriangulatePoint(
    const std::vector<Rigid3d>& cam_from_world,
    const std::vector<Eigen::Vector2d>& normalized_points) {
  const size_t n = cam_from_world.size();
  if (n < 2 || normalized_points.size() != n) return std::nullopt;
  for (size_t i = 0; i < n; ++i) {
    if (!AllFinite(cam_from_world[i]) || !normalized_points[i].allFinite()) return std::nullopt;
  }
  // Centre and scale: X = mean_center + scale * Y, so that the camera centres
  // sit around the origin at unit mean distance in the Y frame.
  Eigen::Vector3d mean_center = Eigen::Vector3d::Zero();
  for (const Rigid3d& pose : cam_from_world) mean_center += CameraCenterInWorld(pose);
  mean_center /= static_cast<double>(n);
  double scale = 0.0;
  for (const Rigid3d& pose : cam_from_world) {
    scale += (CameraCenterInWorld(pose) - mean_center).norm();
  }
  scale /= static_cast<double>(n);
  if (!(scale > kCoincidentCentresTolerance * std::max(1.0, mean_center.norm()))) {
    return std::nullopt;
  }

  // A = sum_i ((I - b b^T) P_i)^T ((I - b b^T) P_i), P_i = [R | (R c + t) / s].
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Rigid3d& pose = cam_from_world[i];
    Eigen::Matrix<double, 3, 4> projection;
    projection.leftCols<3>() = pose.rotation.toRotationMatrix();
    projection.col(3) = (pose.rotation * mean_center + pose.translation) / scale;
    const Eigen::Vector3d bearing = normalized_points[i].homogeneous().normalized();
    const Eigen::Matrix<double, 3, 4> term =
        projection - bearing * (bearing.transpose() * projection);
    a.noalias() += term.transpose() * term;
  }
  // Eigenvalues ascending: column 0 spans the (near) null space.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(a);
  if (solver.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector4d homogeneous = solver.eigenvectors().col(0);
  if (!(std::abs(homogeneous(3)) > kInfinityTolerance)) return std::nullopt;
  const Eigen::Vector3d point = mean_center + scale * (homogeneous.head<3>() / homogeneous(3));
  if (!point.allFinite()) return std::nullopt;
  return point;
}

// Levenberg-Marquardt (Marquardt 1963) with the damping lambda * diag(J^T J):
// on a well-posed point it is Gauss-Newton, converging in two or three steps.
Eigen::Vector3d RefineTriangulatedPoint(const std::vector<const Camera*>& cameras,
                                        const std::vector<Rigid3d>& cam_from_world,
                                        const std::vector<Eigen::Vector2d>& pixels,
                                        const Eigen::Vector3d& point_in_world,
                                        const RefineTriangulationOptions& options) {
  CheckSizes(cameras.size(), cam_from_world.size(), pixels.size(), "RefineTriangulatedPoint");
  for (const Camera* camera : cameras) {
    if (camera == nullptr) throw std::invalid_argument("RefineTriangulatedPoint: null camera");
  }
  if (cameras.empty() || !point_in_world.allFinite()) return point_in_world;
  Eigen::Vector3d point = point_in_world;
  double cost = ReprojectionCost(cameras, cam_from_world, pixels, point);
  if (!std::isfinite(cost)) return point;
  const Eigen::Vector3d first_center = CameraCenterInWorld(cam_from_world[0]);
  double lambda = 1e-6;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    Eigen::Matrix3d jtj;
    Eigen::Vector3d jtr;
    if (!NormalEquations(cameras, cam_from_world, pixels, point, &jtj, &jtr)) break;
    bool accepted = false;
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
      Eigen::Matrix3d damped = jtj;
      damped.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
      step = -damped.ldlt().solve(jtr);
      if (!step.allFinite()) break;
      const Eigen::Vector3d candidate = point + step;
      const double candidate_cost = ReprojectionCost(cameras, cam_from_world, pixels, candidate);
      if (candidate_cost < cost) {
        point = candidate;
        cost = candidate_cost;
        lambda = std::max(lambda * 0.1, 1e-12);
        accepted = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!accepted) break;
    const double distance = (point - first_center).norm();
    if (step.norm() <= options.relative_step_tolerance * distance) break;
  }
  return point;
}

double ComputeTriangulationAngleDeg(const Eigen::Vector3d& center1, const Eigen::Vector3d& center2,
                                    const Eigen::Vector3d& point) {
  const Eigen::Vector3d ray1 = center1 - point;
  const Eigen::Vector3d ray2 = center2 - point;
  return kRadToDeg * std::atan2(ray1.cross(ray2).norm(), ray1.dot(ray2));
}

double TriangulationAngleDeg(const std::vector<Eigen::Vector3d>& centers_in_world,
                             const Eigen::Vector3d& point_in_world) {
  double largest = 0.0;
  for (size_t i = 0; i < centers_in_world.size(); ++i) {
    for (size_t j = i + 1; j < centers_in_world.size(); ++j) {
      largest = std::max(largest, ComputeTriangulationAngleDeg(
                                      centers_in_world[i], centers_in_world[j], point_in_world));
    }
  }
  return largest;
}

bool HasPositiveDepth(const std::vector<Rigid3d>& cam_from_world,
                      const Eigen::Vector3d& point_in_world) {
  for (const Rigid3d& pose : cam_from_world) {
    if (!((pose * point_in_world).z() > 0.0)) return false;
  }
  return true;
}

double ReprojectionErrorPx(const Camera& camera, const Rigid3d& cam_from_world,
                           const Eigen::Vector3d& point_in_world, const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d in_cam = cam_from_world * point_in_world;
  if (!(in_cam.z() > 0.0)) return std::numeric_limits<double>::infinity();
  return (camera.Project(in_cam) - pixel).norm();
}

void TriangulationOptions::Check() const {
  CheckOption(
      min_angle_deg >= 0.0 && min_angle_deg < 180.0,
      "triangulation min_angle_deg must be in [0, 180), got " + std::to_string(min_angle_deg));
  CheckOption(std::isfinite(max_reprojection_error_px) && max_reprojection_error_px > 0.0,
              "triangulation max_reprojection_error_px must be positive and finite, got " +
                  std::to_string(max_reprojection_error_px));
  CheckOption(refinement.max_iterations >= 0,
              "triangulation refinement max_iterations must be non-negative, got " +
                  std::to_string(refinement.max_iterations));
  CheckOption(refinement.relative_step_tolerance >= 0.0,
              "triangulation refinement relative_step_tolerance must be non-negative");
}

const char* TriangulationStatusName(TriangulationStatus status) {
  switch (status) {
    case TriangulationStatus::kOk:
      return "ok";
    case TriangulationStatus::kTooFewViews:
      return "too few views";
    case TriangulationStatus::kDegenerate:
      return "degenerate";
    case TriangulationStatus::kSmallAngle:
      return "small triangulation angle";
    case TriangulationStatus::kBehindCamera:
      return "behind a camera";
    case TriangulationStatus::kLargeError:
      return "large reprojection error";
  }
  return "unknown";
}

TriangulationResult TriangulateAndCheck(const std::vector<const Camera*>& cameras,
                                        const std::vector<Rigid3d>& cam_from_world,
                                        const std::vector<Eigen::Vector2d>& pixels,
                                        const TriangulationOptions& options) {
  CheckSizes(cameras.size(), cam_from_world.size(), pixels.size(), "TriangulateAndCheck");
  TriangulationResult result;
  if (cameras.size() < 2) return result;  // kTooFewViews
  std::vector<Eigen::Vector2d> normalized(cameras.size());
  std::vector<Eigen::Vector3d> centers(cameras.size());
  for (size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i] == nullptr) throw std::invalid_argument("TriangulateAndCheck: null camera");
    normalized[i] = cameras[i]->PixelToNormalized(pixels[i]);
    centers[i] = CameraCenterInWorld(cam_from_world[i]);
  }
  const std::optional<Eigen::Vector3d> linear = TriangulatePoint(cam_from_world, normalized);
  if (!linear) {
    result.status = TriangulationStatus::kDegenerate;
    return result;
  }
  result.point_in_world = options.refine ? RefineTriangulatedPoint(cameras, cam_from_world, pixels,
                                                                   *linear, options.refinement)
                                         : *linear;
  result.angle_deg = TriangulationAngleDeg(centers, result.point_in_world);
  double sum_error = 0.0;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const double error =
        ReprojectionErrorPx(*cameras[i], cam_from_world[i], result.point_in_world, pixels[i]);
    result.max_reprojection_error_px = std::max(result.max_reprojection_error_px, error);
    sum_error += error;
  }
  result.mean_reprojection_error_px = sum_error / static_cast<double>(cameras.size());
  if (result.angle_deg < options.min_angle_deg) {
    result.status = TriangulationStatus::kSmallAngle;
  } else if (!HasPositiveDepth(cam_from_world, result.point_in_world)) {
    result.status = TriangulationStatus::kBehindCamera;
  } else if (result.max_reprojection_error_px > options.max_reprojection_error_px) {
    result.status = TriangulationStatus::kLargeError;
  } else {
    result.status = TriangulationStatus::kOk;
  }
  return result;
}

}  // namespace bimodal
