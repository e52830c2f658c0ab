#include "tools/sim/gps.h"

#include <cmath>

namespace bimodal {

std::vector<Eigen::Vector3d> GpsErrors(const std::vector<double>& times_s,
                                       const GpsNoiseOptions& options, Random& random) {
  const Eigen::Vector3d sigma(options.horizontal_sigma_m, options.horizontal_sigma_m,
                              options.vertical_sigma_m);
  std::vector<Eigen::Vector3d> errors;
  errors.reserve(times_s.size());
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < times_s.size(); ++k) {
    double a = 0.0;
    if (k > 0 && options.correlation_s > 0) {
      a = std::exp(-(times_s[k] - times_s[k - 1]) / options.correlation_s);
    }
    const double innovation = std::sqrt(1.0 - a * a);
    for (int axis = 0; axis < 3; ++axis) {
      error[axis] = a * error[axis] + innovation * random.Normal(0.0, sigma[axis]);
    }
    errors.push_back(error);
  }
  return errors;
}

}  // namespace bimodal
