#include "localizer/locate_drawing.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

namespace bimodal {
namespace {

// ENU metres to pixels: north up, a square view.
struct View {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double metres_per_px = 1.0;
  int size = 900;
  cv::Point operator()(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = (p - center) / metres_per_px;
    return {static_cast<int>(std::lround(size / 2.0 + d.x())),
            static_cast<int>(std::lround(size / 2.0 - d.y()))};
  }
};

void Cross(cv::Mat& image, const cv::Point& at, const cv::Scalar& colour, int half) {
  cv::line(image, at - cv::Point(half, half), at + cv::Point(half, half), colour, 2, cv::LINE_AA);
  cv::line(image, at - cv::Point(half, -half), at + cv::Point(half, -half), colour, 2, cv::LINE_AA);
}

}  // namespace

cv::Mat DrawLocateResult(const Locator& locator, const LocateResult& result,
                         const std::vector<CellRecord>& cells,
                         const std::vector<TruthRecord>& truth, int size_px) {
  const FusionEstimate& e = result.estimate;
  const EnuFrame& frame = locator.frame();
  std::optional<Eigen::Vector2d> truth_in_enu;
  const std::string id = result.report                           ? result.report->report_id
                         : result.shot && result.shot->report_id ? *result.shot->report_id
                                                                 : std::string();
  for (const TruthRecord& t : truth) {
    if (t.report_id == id) truth_in_enu = frame.ToEnu(t.position).head<2>();
  }
  // The view holds the cloud, the estimate's circle and the truth.
  Eigen::Vector2d low = e.position_in_enu.array() - std::max(e.radius_m, 5.0);
  Eigen::Vector2d high = e.position_in_enu.array() + std::max(e.radius_m, 5.0);
  for (const Eigen::Vector2d& p : e.cloud) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  if (truth_in_enu) {
    low = low.cwiseMin(*truth_in_enu);
    high = high.cwiseMax(*truth_in_enu);
  }
  View view;
  view.size = size_px;
  view.center = 0.5 * (low + high);
  view.metres_per_px = 1.1 * (high - low).maxCoeff() / size_px;
  cv::Mat image(size_px, size_px, CV_8UC3, cv::Scalar(255, 255, 255));
  if (locator.vision()) {
    for (const Landmark& l : locator.vision()->map().landmarks) {
      cv::circle(image, view(locator.MapToFusion(l.position_in_map)), 1, cv::Scalar(170, 170, 170),
                 cv::FILLED);
    }
  }
  for (const CellRecord& cell : cells) {
    const cv::Point at = view(frame.ToEnu(cell.position).head<2>());
    const std::vector<cv::Point> triangle = {at + cv::Point(0, -9), at + cv::Point(-8, 6),
                                             at + cv::Point(8, 6)};
    cv::fillConvexPoly(image, triangle, cv::Scalar(200, 90, 30), cv::LINE_AA);
  }
  double top = 0.0;
  for (const double w : e.cloud_weights) top = std::max(top, w);
  for (size_t i = 0; i < e.cloud.size(); ++i) {
    const double share = top > 0.0 ? e.cloud_weights[i] / top : 0.0;
    cv::circle(image, view(e.cloud[i]), 3, cv::Scalar(0, 220 * (1.0 - share), 255), cv::FILLED,
               cv::LINE_AA);
  }
  if (result.visual) {
    for (const VisualCandidate& c : result.visual->candidates) {
      cv::circle(image, view(c.position), 8, cv::Scalar(0, 160, 0), 2, cv::LINE_AA);
    }
  }
  if (result.radio && result.radio->fix.status != RadioStatus::kFailed) {
    Cross(image, view(result.radio->fix.position_in_enu), cv::Scalar(200, 90, 30), 7);
  }
  const cv::Point estimate = view(e.position_in_enu);
  cv::circle(image, estimate, static_cast<int>(std::lround(e.radius_m / view.metres_per_px)),
             cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
  Cross(image, estimate, cv::Scalar(0, 0, 220), 7);
  if (truth_in_enu) Cross(image, view(*truth_in_enu), cv::Scalar(0, 0, 0), 7);
  // Scale bar: the largest of 1, 2, 5 x 10^k metres within a fifth of the view.
  const double span = size_px * view.metres_per_px / 5.0;
  const double decade = std::pow(10.0, std::floor(std::log10(span)));
  const double bar = span >= 5 * decade ? 5 * decade : span >= 2 * decade ? 2 * decade : decade;
  const int bar_px = static_cast<int>(std::lround(bar / view.metres_per_px));
  cv::line(image, {20, size_px - 20}, {20 + bar_px, size_px - 20}, cv::Scalar(0, 0, 0), 3);
  cv::putText(image, std::to_string(static_cast<long>(bar)) + " m", {20, size_px - 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(image,
              std::to_string(e.particles) + " particles, " + std::to_string(e.iterations) +
                  " iterations, status " + e.status,
              {20, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return image;
}

}  // namespace bimodal
