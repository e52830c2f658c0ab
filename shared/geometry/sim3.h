// Closed-form similarity between point sets (Umeyama 1991, through Eigen),
// and the principal axes of a point set, which tell whether its rotation is
// observable (points on one line leave the rotation about that line free).
// The robust (RANSAC) version lives with the estimators of the geometry core.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "shared/geometry/rigid3.h"

namespace bimodal {

// Principal component analysis of a point set: centroid, the direction of
// largest spread, and the singular values of the centred points
// (decreasing). All zero but the axis (x) for no points.
struct PrincipalAxes {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  Eigen::Vector3d singular = Eigen::Vector3d::Zero();
};

PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points);

// Camera centres whose second principal spread is below this fraction of the
// first lie on one line to rounding, for the mapper's collinearity tests
// (geo-registration, alignment).
constexpr double kCollinearSpreadRatio = 1e-6;

// Whether the points spread off a line: the second singular value exceeds
// `min_ratio` times the first (which is positive). False for collinear points
// (the rotation about their line is unobservable) and coincident ones.
bool SpreadOffLine(const PrincipalAxes& axes, double min_ratio);

// The least-squares similarity `b_from_a` with b_from_a * points_a[i] ~ points_b[i].
// Returns nullopt for fewer than 3 pairs, mismatched sizes, or degenerate
// (collinear or coincident) configurations.
std::optional<Sim3d> EstimateSim3(const std::vector<Eigen::Vector3d>& points_a,
                                  const std::vector<Eigen::Vector3d>& points_b);

// Same, without scale (a rigid transform).
std::optional<Rigid3d> EstimateRigid3(const std::vector<Eigen::Vector3d>& points_a,
                                      const std::vector<Eigen::Vector3d>& points_b);

}  // namespace bimodal
