#include "shared/features/matching.h"

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "shared/util/error.h"

namespace bimodal {
namespace {

cv::Mat AsFloat(const DescriptorMatrix& descriptors) {
  const cv::Mat bytes(static_cast<int>(descriptors.rows()), static_cast<int>(descriptors.cols()),
                      CV_8U, const_cast<uint8_t*>(descriptors.data()));
  cv::Mat floats;
  bytes.convertTo(floats, CV_32F);
  return floats;
}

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
  const cv::Mat a = AsFloat(descriptors1), b = AsFloat(descriptors2);
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> forward;
  matcher.knnMatch(a, b, forward, 2);
  std::vector<int> backward;  // nearest in the first set of each second-set row
  if (options.mutual) {
    std::vector<cv::DMatch> reverse;
    matcher.match(b, a, reverse);
    backward.assign(static_cast<size_t>(b.rows), -1);
    for (const cv::DMatch& m : reverse) backward[static_cast<size_t>(m.queryIdx)] = m.trainIdx;
  }
  for (const std::vector<cv::DMatch>& pair : forward) {
    if (pair.size() < 2) continue;
    const cv::DMatch& best = pair[0];
    if (!(best.distance < options.ratio * pair[1].distance)) continue;
    if (options.mutual && backward[static_cast<size_t>(best.trainIdx)] != best.queryIdx) continue;
    matches.push_back({best.queryIdx, best.trainIdx, best.distance});
  }
  return matches;
}

}  // namespace bimodal
