#include "shared/geometry/sim3.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace bimodal {
namespace {

// Umeyama's rotation is refused when the second singular value of either
// centred point set is below this fraction of the first: the rotation about
// the line (or everything, for one point) is then unobservable.
constexpr double kMinSpreadRatio = 1e-9;

std::optional<Eigen::Matrix4d> Umeyama(const std::vector<Eigen::Vector3d>& points_a,
                                       const std::vector<Eigen::Vector3d>& points_b,
                                       bool with_scale) {
  if (points_a.size() != points_b.size() || points_a.size() < 3) return std::nullopt;
  if (!SpreadOffLine(ComputePrincipalAxes(points_a), kMinSpreadRatio) ||
      !SpreadOffLine(ComputePrincipalAxes(points_b), kMinSpreadRatio)) {
    return std::nullopt;
  }
  Eigen::Matrix3Xd a(3, points_a.size());
  Eigen::Matrix3Xd b(3, points_b.size());
  for (size_t i = 0; i < points_a.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = points_a[i];
    b.col(static_cast<Eigen::Index>(i)) = points_b[i];
  }
  const Eigen::Matrix4d transform = Eigen::umeyama(a, b, with_scale);
  if (!transform.allFinite()) return std::nullopt;
  return transform;
}

}  // namespace

PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points) {
  PrincipalAxes axes;
  if (points.empty()) return axes;
  Eigen::Matrix3Xd centred(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) {
    centred.col(static_cast<Eigen::Index>(i)) = points[i];
  }
  axes.centroid = centred.rowwise().mean();
  centred.colwise() -= axes.centroid;
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred, Eigen::ComputeThinU);
  axes.singular = svd.singularValues();
  axes.axis = svd.matrixU().col(0);
  return axes;
}

bool SpreadOffLine(const PrincipalAxes& axes, double min_ratio) {
  return axes.singular(0) > 0.0 && axes.singular(1) > min_ratio * axes.singular(0);
}

std::optional<Sim3d> EstimateSim3(const std::vector<Eigen::Vector3d>& points_a,
                                  const std::vector<Eigen::Vector3d>& points_b) {
  const auto transform = Umeyama(points_a, points_b, true);
  if (!transform) return std::nullopt;
  const Eigen::Matrix3d scaled_rotation = transform->topLeftCorner<3, 3>();
  Sim3d sim3;
  sim3.scale = std::cbrt(scaled_rotation.determinant());
  sim3.rotation = Eigen::Quaterniond(scaled_rotation / sim3.scale).normalized();
  sim3.translation = transform->topRightCorner<3, 1>();
  return sim3;
}

std::optional<Rigid3d> EstimateRigid3(const std::vector<Eigen::Vector3d>& points_a,
                                      const std::vector<Eigen::Vector3d>& points_b) {
  const auto transform = Umeyama(points_a, points_b, false);
  if (!transform) return std::nullopt;
  const Eigen::Matrix3d rotation = transform->topLeftCorner<3, 3>();
  return Rigid3d(Eigen::Quaterniond(rotation).normalized(), transform->topRightCorner<3, 1>());
}

}  // namespace bimodal
