// Point estimates of an equal-weight particle cloud (positions in m, ENU):
// the fusion filter's answer given a visual mode (fusion.h) where the
// cloud's density is not known at its particles.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace bimodal {

// The mean of `points` moved towards their densest part: `shifts` times, the
// mean of the half of the points nearest the current centre (a flat-kernel
// mean shift whose bandwidth is the median distance; Fukunaga and Hostetler
// 1975). A radio posterior is skewed, its tail reaching away from the masts,
// and its mean lies off its bulk; a symmetric one keeps its mean. Zero for
// no points.
Eigen::Vector2d CentralMean(const std::vector<Eigen::Vector2d>& points, int shifts);

// How many of `points` lie within `radius` (m) of `center`.
size_t CountWithin(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& center,
                   double radius);

// The densest point of `points`, and how many of them lie within `radius`
// (m) of it: the mode of their kernel density, found by mean shift
// (Comaniciu and Meer 2002) from the densest of kDensestStarts to twice as
// many of the points (all of them when fewer), spread over their order (a
// resampled cloud is in no spatial order). The kernel is a Gaussian of Silverman's bandwidth for
// two dimensions (sigma n^(-1/6), sigma the cloud's RMS spread per axis), and at least half of
// `radius`: the answer is judged within `radius` of it, a density smoothed over less is the
// particles' noise, and a cloud far narrower than that (a visual fix) then gives its plain mean. A
// cloud of several parts (the masts' powers can fit two places) gives a point in the part of most
// mass near it, where its mean, or its central mean, can fall between the parts, where the phone is
// not. Zero and 0 for no points.
inline constexpr size_t kDensestStarts = 64;
std::pair<Eigen::Vector2d, size_t> DensestCentre(const std::vector<Eigen::Vector2d>& points,
                                                 double radius);

}  // namespace bimodal
