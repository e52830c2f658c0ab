// The descriptor index of a map's landmarks, for the localizer's 2D-3D
// matching: randomised k-d trees (FLANN, Muja and Lowe 2009) over the
// descriptors of every key-frame keypoint that observes a landmark (each
// landmark as each key frame saw it, so that a shot from another viewpoint
// finds the view nearest its own; the landmark's representative descriptor
// when no key frame has descriptors), built once per map. A query costs
// about `checks` distance evaluations whatever the map's size (the trees'
// depth grows with its logarithm), where exhaustive matching grows with it.
//
// A landmark is matched by one shot feature at most (the nearest).
//
// Queries may be restricted to a subset of landmarks (those the retrieved key
// frames see): of the k nearest in the whole map, those outside the subset
// are skipped. Lowe's ratio test then compares the nearest allowed landmark
// with the nearest allowed descriptor of another landmark; when none of the k
// is one, with the k-th, which that one cannot be nearer than (so the test is
// only stricter).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>

#include "shared/map/map.h"

namespace bimodal {

struct LandmarkIndexOptions {
  int trees = 4;       // randomised k-d trees
  int checks = 128;    // leaves visited per query (accuracy / time)
  int neighbours = 8;  // k nearest fetched per query
  uint64_t seed = 1;   // the trees' random split dimensions
  void Check() const;  // throws ConfigError naming the field
};

struct LandmarkMatch {
  int feature = 0;      // row of the shot's descriptors
  size_t landmark = 0;  // index into Map::landmarks
  float distance = 0.0f;
};

class LandmarkIndex {
 public:
  // Descriptors that are not 128 bytes are not indexed.
  LandmarkIndex(const Map& map, const LandmarkIndexOptions& options);

  size_t size() const { return landmark_of_row_.size(); }  // descriptors indexed

  // Ratio-tested matches of `descriptors` (rows) to landmarks with
  // allowed[landmark] != 0 (all when `allowed` is empty); in order of feature.
  std::vector<LandmarkMatch> Match(const DescriptorMatrix& descriptors, double ratio,
                                   const std::vector<char>& allowed) const;

 private:
  LandmarkIndexOptions options_;
  std::vector<size_t> landmark_of_row_;
  cv::Mat data_;  // float, one row per indexed landmark (FLANN keeps a view of it)
  std::unique_ptr<cv::flann::Index> index_;
};

}  // namespace bimodal
