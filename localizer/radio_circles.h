// The paper's RSS method (3.2, eq. 6). For two cells i and j the power
// difference gives the distance ratio k = d_i / d_j:
//   log10 k = (A_i - A_j) / (10 n) + N(0, 2 sigma^2 (1 - rho) / (100 n^2)),
// A the attenuation (P0 - rss for the log-distance model), and the points
// with that ratio form an Apollonius circle. The method takes the weighted
// least-squares point of all circles.
#pragma once

#include <Eigen/Core>

namespace bimodal {

// The locus |x - c_i|^2 + h_i^2 = k^2 (|x - c_j|^2 + h_j^2) on the ground,
// h the antenna heights above the phone: with h = 0 the paper's circle,
// centre (k^2 c_j - c_i) / (k^2 - 1) and radius k D / |k^2 - 1|, D = |c_i -
// c_j|; heights shift the radius (r^2 gains (h_i^2 - k^2 h_j^2) / (k^2 - 1)).
// k = 1 is a line normal to c_j - c_i (is_line) through `center`: the
// perpendicular bisector when the heights are equal.
struct ApolloniusCircle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // a point of the line when is_line
  double radius_m = 0.0;
  bool is_line = false;  // |k^2 - 1| too small: the bisector, no finite circle
  bool empty = false;    // heights make r^2 < 0: no point on the ground has ratio k
};

ApolloniusCircle MakeApolloniusCircle(const Eigen::Vector2d& mast_i, double height_i_m,
                                      const Eigen::Vector2d& mast_j, double height_j_m, double k);

// The variance of log10 k (eq. 6) for shadowing sigma_i, sigma_j (dB),
// local exponents n_i, n_j and correlation rho; with equal sigma and n it is
// 2 sigma^2 (1 - rho) / (100 n^2).
double LogRatioVariance(double sigma_i_db, double sigma_j_db, double n_i, double n_j, double rho);

}  // namespace bimodal
