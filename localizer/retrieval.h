// Retrieval (paper 3.1, figure 3): which key frames the shot was taken near,
// as a probability over the map's key frames, not only the nearest.
//
// Each key frame k has the Hamming distance d_k between its grid signature
// and the shot's (shared/features/signature.h). Most key frames do not show
// the shot's place, so the distances are mostly a "null" population: its
// centre m (median) and spread s (1.4826 x the median absolute deviation,
// at least 1 bit) give each key frame a score z_k = (m - d_k) / s, how many
// null spreads nearer than chance it is. The probability is the softmax
//   p_k = exp(z_k / T) / sum_j exp(z_j / T)
// with temperature T (default 1). With fewer than 5 key frames the spread is
// not measurable; s is then the square root of the median distance (about a
// binomial spread).
//
// A search area (an ENU centre and radius, from the radio estimate) leaves
// out the key frames whose centre lies horizontally outside it (p_k = 0);
// the null population is still every key frame's.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/map/map.h"

namespace bimodal {

struct SearchArea {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // map frame x, y (ENU metres)
  double radius = 0.0;                               // > 0
};

struct RetrievalOptions {
  double temperature = 1.0;  // > 0
  std::optional<SearchArea> search_area;
  void Check() const;  // throws ConfigError naming the field
};

struct RetrievalCandidate {
  size_t key_frame = 0;  // index into Map::key_frames
  int distance = 0;      // Hamming distance of signatures
  double score = 0.0;    // z (see above)
  double probability = 0.0;
  double log_probability = 0.0;  // exact where `probability` underflows to 0
};

struct RetrievalResult {
  // Every key frame with a signature inside the search area, by decreasing
  // probability (ties by index). Empty with a reason when none qualifies.
  std::vector<RetrievalCandidate> candidates;
  double null_median = 0.0;
  double null_spread = 0.0;
  std::string reason;
};

// The shot's signature must have the key frames' layout; key frames whose
// signature size differs (or is missing) are left out.
RetrievalResult Retrieve(const Map& map, const std::vector<uint8_t>& shot_signature,
                         const RetrievalOptions& options);

}  // namespace bimodal
