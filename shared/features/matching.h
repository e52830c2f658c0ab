// Descriptor matching between two sets of features: nearest neighbours by
// Euclidean distance (exhaustive: squared distances from one matrix product
// per block of rows, so both directions of the mutual check cost one pass),
// Lowe's ratio test, and the mutual check (each match is also the other
// side's nearest). The mapper's frame matching and the localizer's 2D-3D
// matching both use it.
#pragma once

#include <vector>

#include "shared/map/map.h"

namespace bimodal {

struct MatchOptions {
  // Lowe (2004): the nearest must be nearer than `ratio` times the second
  // nearest; 0.8 rejects 90% of false matches and 5% of true ones there.
  double ratio = 0.8;
  bool mutual = true;
  void Check() const;  // throws ConfigError naming the field
};

struct FeatureMatch {
  int index1 = 0;  // row in the first descriptor matrix
  int index2 = 0;  // row in the second
  float distance = 0.0f;
};

// Matches in order of index1. Fewer than two descriptors on the second side
// give no matches (no ratio test possible). Deterministic.
std::vector<FeatureMatch> MatchDescriptors(const DescriptorMatrix& descriptors1,
                                           const DescriptorMatrix& descriptors2,
                                           const MatchOptions& options);

}  // namespace bimodal
