#include "localizer/landmark_index.h"

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>

#include "shared/util/error.h"

namespace bimodal {

void LandmarkIndexOptions::Check() const {
  CheckOption(trees >= 1 && trees <= 64, "index trees must be in [1, 64]");
  CheckOption(checks >= 1, "index checks must be >= 1");
  CheckOption(neighbours >= 2, "index neighbours must be >= 2 (the ratio test needs two)");
}

LandmarkIndex::LandmarkIndex(const Map& map, const LandmarkIndexOptions& options)
    : options_(options) {
  options.Check();
  std::map<uint64_t, size_t> index_of_id;
  for (size_t i = 0; i < map.landmarks.size(); ++i) index_of_id[map.landmarks[i].landmark_id] = i;
  std::vector<const uint8_t*> rows;
  std::vector<char> has_view(map.landmarks.size(), 0);
  for (const KeyFrame& key : map.key_frames) {
    if (key.descriptors.cols() != 128) continue;
    for (size_t k = 0; k < key.landmark_ids.size(); ++k) {
      const auto found = index_of_id.find(key.landmark_ids[k]);
      if (found == index_of_id.end()) continue;
      landmark_of_row_.push_back(found->second);
      rows.push_back(key.descriptors.row(static_cast<Eigen::Index>(k)).data());
      has_view[found->second] = 1;
    }
  }
  for (size_t i = 0; i < map.landmarks.size(); ++i) {
    if (!has_view[i] && map.landmarks[i].descriptor.size() == 128) {
      landmark_of_row_.push_back(i);
      rows.push_back(map.landmarks[i].descriptor.data());
    }
  }
  if (landmark_of_row_.empty()) return;
  data_.create(static_cast<int>(landmark_of_row_.size()), 128, CV_32F);
  for (size_t r = 0; r < rows.size(); ++r) {
    auto* row = data_.ptr<float>(static_cast<int>(r));
    for (int c = 0; c < 128; ++c) row[c] = rows[r][c];
  }
  // FLANN draws its split dimensions from OpenCV's thread-local generator
  // and shuffles with std::random_shuffle (std::rand): seed both, and
  // restore OpenCV's after (nothing else in the project uses std::rand).
  const cv::RNG saved = cv::theRNG();
  cv::theRNG() = cv::RNG(options.seed);
  std::srand(static_cast<unsigned>(options.seed));
  index_ = std::make_unique<cv::flann::Index>(data_, cv::flann::KDTreeIndexParams(options.trees),
                                              cvflann::FLANN_DIST_L2);
  cv::theRNG() = saved;
}

std::vector<LandmarkMatch> LandmarkIndex::Match(const DescriptorMatrix& descriptors, double ratio,
                                                const std::vector<char>& allowed) const {
  std::vector<LandmarkMatch> matches;
  if (!index_ || descriptors.rows() == 0) return matches;
  const int k = std::min<int>(options_.neighbours, static_cast<int>(landmark_of_row_.size()));
  if (k < 2) return matches;
  cv::Mat queries(static_cast<int>(descriptors.rows()), 128, CV_32F);
  for (int r = 0; r < queries.rows; ++r) {
    auto* row = queries.ptr<float>(r);
    for (int c = 0; c < 128; ++c) row[c] = descriptors(r, c);
  }
  cv::Mat indices, distances2;  // squared L2
  index_->knnSearch(queries, indices, distances2, k, cv::flann::SearchParams(options_.checks));
  const auto ratio2 = static_cast<float>(ratio * ratio);
  for (int r = 0; r < queries.rows; ++r) {
    const int* row_indices = indices.ptr<int>(r);
    const float* row_d2 = distances2.ptr<float>(r);
    int first = -1, valid = 0;
    size_t first_landmark = 0;
    float second_d2 = -1.0f;
    for (int j = 0; j < k; ++j) {
      if (row_indices[j] < 0) break;
      valid = j + 1;
      const size_t landmark = landmark_of_row_[static_cast<size_t>(row_indices[j])];
      if (!allowed.empty() && !allowed[landmark]) continue;
      if (first < 0) {
        first = j;
        first_landmark = landmark;
      } else if (landmark != first_landmark) {
        second_d2 = row_d2[j];
        break;
      }
    }
    if (second_d2 < 0.0f) {
      // No other allowed landmark among the k: the k-th bounds its distance,
      // when the search returned all k and the first allowed is not the k-th.
      if (valid < k || first == k - 1) continue;
      second_d2 = row_d2[k - 1];
    }
    if (first < 0 || !(row_d2[first] < ratio2 * second_d2)) continue;
    matches.push_back({r, first_landmark, std::sqrt(std::max(0.0f, row_d2[first]))});
  }
  // One feature per landmark: the nearest (several SIFT orientations at one
  // spot would otherwise count one landmark several times).
  std::map<size_t, size_t> best;  // landmark -> index in matches
  for (size_t i = 0; i < matches.size(); ++i) {
    const auto [it, inserted] = best.emplace(matches[i].landmark, i);
    if (!inserted && matches[i].distance < matches[it->second].distance) it->second = i;
  }
  std::vector<LandmarkMatch> unique;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (best.at(matches[i].landmark) == i) unique.push_back(matches[i]);
  }
  return unique;
}

}  // namespace bimodal
