#include "shared/geometry/sim3.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace bimodal {
namespace {

// Umeyama's rotation is refused when the second singular value of either
// centred point set is below this fraction of the first: the rotation about
// the line (or everything, for one point) is then unobservable.
constexpr double kMinSpreadRatio = 1e-9;

// The principal axes of the columns of `points` (3 x n).
PrincipalAxes AxesOfColumns(const Eigen::Matrix3Xd& points) {
  PrincipalAxes axes;
  if (points.cols() == 0) return axes;
  axes.centroid = points.rowwise().mean();
  const Eigen::Matrix3Xd centred = points.colwise() - axes.centroid;
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred, Eigen::ComputeThinU);
  axes.singular = svd.singularValues();
  axes.axis = svd.matrixU().col(0);
  return axes;
}

Eigen::Matrix3Xd Columns(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd columns(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) {
    columns.col(static_cast<Eigen::Index>(i)) = points[i];
  }
  return columns;
}

std::optional<Eigen::Matrix4d> Umeyama(const std::vector<Eigen::Vector3d>& points_a,
                                       const std::vector<Eigen::Vector3d>& points_b,
                                       bool with_scale) {
  if (points_a.size() != points_b.size() || points_a.size() < 3) return std::nullopt;
  const Eigen::Matrix3Xd a = Columns(points_a);
  const Eigen::Matrix3Xd b = Columns(points_b);
  if (!SpreadOffLine(AxesOfColumns(a), kMinSpreadRatio) ||
      !SpreadOffLine(AxesOfColumns(b), kMinSpreadRatio)) {
    return std::nullopt;
  }
  const Eigen::Matrix4d transform = Eigen::umeyama(a, b, with_scale);
  if (!transform.allFinite()) return std::nullopt;
  return transform;
}

}  // namespace

PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points) {
  return AxesOfColumns(Columns(points));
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
