// GPS errors of the geotags: a first-order Gauss-Markov process per axis
// (exponentially correlated in time, stationary from the first fix), the usual
// model for the slowly wandering error of a consumer receiver.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "shared/util/random.h"

namespace bimodal {

struct GpsNoiseOptions {
  double horizontal_sigma_m = 3.0;  // per axis (east, north)
  double vertical_sigma_m = 5.0;
  double correlation_s = 10.0;  // 0: independent fixes
};

// One error (east, north, up; metres) per fix time (seconds, increasing).
// Each axis: e_k = a e_(k-1) + sqrt(1 - a^2) sigma w_k, a = exp(-dt / tau),
// e_0 ~ N(0, sigma^2), so every e_k has standard deviation sigma.
std::vector<Eigen::Vector3d> GpsErrors(const std::vector<double>& times_s,
                                       const GpsNoiseOptions& options, Random& random);

}  // namespace bimodal
