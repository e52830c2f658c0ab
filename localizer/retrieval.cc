#include "localizer/retrieval.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shared/features/signature.h"
#include "shared/util/error.h"

namespace bimodal {
namespace {

double Median(std::vector<double> values) {
  const size_t half = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(half), values.end());
  const double upper = values[half];
  if (values.size() % 2 == 1) return upper;
  return 0.5 *
         (upper + *std::max_element(values.begin(), values.begin() + static_cast<long>(half)));
}

constexpr size_t kMinForSpread = 5;

}  // namespace

void RetrievalOptions::Check() const {
  CheckOption(std::isfinite(temperature) && temperature > 0.0,
              "retrieval temperature must be positive, got " + std::to_string(temperature));
  if (search_area) {
    CheckOption(search_area->center.allFinite(), "search area centre must be finite");
    CheckOption(std::isfinite(search_area->radius) && search_area->radius > 0.0,
                "search area radius must be positive, got " + std::to_string(search_area->radius));
  }
}

RetrievalResult Retrieve(const Map& map, const std::vector<uint8_t>& shot_signature,
                         const RetrievalOptions& options) {
  options.Check();
  RetrievalResult result;
  std::vector<double> distances;
  size_t with_signature = 0, outside = 0;
  for (size_t k = 0; k < map.key_frames.size(); ++k) {
    const KeyFrame& key = map.key_frames[k];
    if (key.signature.empty() || key.signature.size() != shot_signature.size()) continue;
    ++with_signature;
    const int distance = SignatureDistance(shot_signature, key.signature);
    distances.push_back(distance);
    if (options.search_area) {
      const Eigen::Vector3d center = CameraCenterInWorld(key.cam_from_map);
      if ((center.head<2>() - options.search_area->center).norm() > options.search_area->radius) {
        ++outside;
        continue;
      }
    }
    RetrievalCandidate candidate;
    candidate.key_frame = k;
    candidate.distance = distance;
    result.candidates.push_back(candidate);
  }
  if (result.candidates.empty()) {
    result.reason = with_signature == 0
                        ? "the map's key frames have no retrieval signature of the shot's layout"
                        : "none of the " + std::to_string(with_signature) +
                              " key frames lies in the search area (" + std::to_string(outside) +
                              " outside)";
    return result;
  }
  // The null population: all key frames with a signature, inside the area or not.
  result.null_median = Median(distances);
  if (distances.size() >= kMinForSpread) {
    std::vector<double> deviations;
    for (const double d : distances) deviations.push_back(std::abs(d - result.null_median));
    result.null_spread = 1.4826 * Median(deviations);
  } else {
    result.null_spread = std::sqrt(std::max(1.0, result.null_median));
  }
  result.null_spread = std::max(1.0, result.null_spread);
  double max_score = -std::numeric_limits<double>::infinity();
  for (RetrievalCandidate& c : result.candidates) {
    c.score = (result.null_median - c.distance) / result.null_spread;
    max_score = std::max(max_score, c.score);
  }
  double sum = 0.0;  // at least 1: the best term is exp(0)
  for (const RetrievalCandidate& c : result.candidates) {
    sum += std::exp((c.score - max_score) / options.temperature);
  }
  const double log_sum = std::log(sum);
  for (RetrievalCandidate& c : result.candidates) {
    c.log_probability = (c.score - max_score) / options.temperature - log_sum;
    c.probability = std::exp(c.log_probability);
  }
  std::stable_sort(result.candidates.begin(), result.candidates.end(),
                   [](const RetrievalCandidate& a, const RetrievalCandidate& b) {
                     return a.probability > b.probability;
                   });
  return result;
}

}  // namespace bimodal
