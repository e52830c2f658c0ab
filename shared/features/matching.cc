#include "shared/features/matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "shared/util/error.h"

namespace bimodal {
namespace {

using FloatMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

void MatchOptions::Check() const {
  CheckOption(ratio > 0.0 && ratio <= 1.0, "match ratio must be in (0, 1]");
}

std::vector<FeatureMatch> MatchDescriptors(const DescriptorMatrix& descriptors1,
                                           const DescriptorMatrix& descriptors2,
                                           const MatchOptions& options) {
  options.Check();
  CheckOption(descriptors1.rows() == 0 || descriptors2.rows() == 0 ||
                  descriptors1.cols() == descriptors2.cols(),
              "descriptors of different lengths cannot be matched");
  std::vector<FeatureMatch> matches;
  if (descriptors1.rows() == 0 || descriptors2.rows() < 2) return matches;
  const FloatMatrix a = descriptors1.cast<float>(), b = descriptors2.cast<float>();
  const auto n1 = static_cast<int>(a.rows()), n2 = static_cast<int>(b.rows());
  // Squared distances |a|^2 + |b|^2 - 2 a.b, a block of rows at a time (one
  // GEMM each, bounded memory): every row's two nearest and every column's
  // nearest, i.e. both directions of the mutual check from one product.
  const Eigen::VectorXf norms1 = a.rowwise().squaredNorm();
  const Eigen::VectorXf norms2 = b.rowwise().squaredNorm();
  const float* n2_data = norms2.data();
  std::vector<int> best(static_cast<size_t>(n1), -1);
  std::vector<float> best_d2(static_cast<size_t>(n1)), second_d2(static_cast<size_t>(n1));
  std::vector<int> column_best(static_cast<size_t>(n2), -1);
  std::vector<float> column_d2(static_cast<size_t>(n2), std::numeric_limits<float>::infinity());
  constexpr int kBlock = 512;
  FloatMatrix products;
  for (int r0 = 0; r0 < n1; r0 += kBlock) {
    const int r1 = std::min(n1, r0 + kBlock);
    products.noalias() = -2.0f * a.middleRows(r0, r1 - r0) * b.transpose();
    for (int r = r0; r < r1; ++r) {
      const float* row = products.row(r - r0).data();
      const float n1_r = norms1[r];
      float d_best = std::numeric_limits<float>::infinity(), d_second = d_best;
      int j_best = -1;
      for (int j = 0; j < n2; ++j) {
        const float d2 = std::max(0.0f, row[j] + n1_r + n2_data[j]);
        if (d2 < d_best) {
          d_second = d_best;
          d_best = d2;
          j_best = j;
        } else if (d2 < d_second) {
          d_second = d2;
        }
        if (d2 < column_d2[static_cast<size_t>(j)]) {
          column_d2[static_cast<size_t>(j)] = d2;
          column_best[static_cast<size_t>(j)] = r;
        }
      }
      best[static_cast<size_t>(r)] = j_best;
      best_d2[static_cast<size_t>(r)] = d_best;
      second_d2[static_cast<size_t>(r)] = d_second;
    }
  }
  const auto ratio2 = static_cast<float>(options.ratio * options.ratio);
  for (int r = 0; r < n1; ++r) {
    const int j = best[static_cast<size_t>(r)];
    if (j < 0 || !(best_d2[static_cast<size_t>(r)] < ratio2 * second_d2[static_cast<size_t>(r)])) {
      continue;
    }
    if (options.mutual && column_best[static_cast<size_t>(j)] != r) continue;
    matches.push_back({r, j, std::sqrt(best_d2[static_cast<size_t>(r)])});
  }
  return matches;
}

}  // namespace bimodal
