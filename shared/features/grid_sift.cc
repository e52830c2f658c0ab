#include "shared/features/grid_sift.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/util/error.h"

namespace bimodal {
namespace {

constexpr int kDescriptorSize = 128;
constexpr float kUpscaleBiasPx = 0.25f;

struct Candidate {
  cv::KeyPoint keypoint;  // in the detection image
  int cell = 0;
  cv::Mat descriptor;  // 1 x 128, CV_32F, as OpenCV computes it
};

// Strongest first; position breaks ties so that the order is total.
bool Stronger(const Candidate& a, const Candidate& b) {
  if (a.keypoint.response != b.keypoint.response) return a.keypoint.response > b.keypoint.response;
  if (a.keypoint.pt.y != b.keypoint.pt.y) return a.keypoint.pt.y < b.keypoint.pt.y;
  if (a.keypoint.pt.x != b.keypoint.pt.x) return a.keypoint.pt.x < b.keypoint.pt.x;
  return a.keypoint.angle < b.keypoint.angle;
}

// The pixel range [x0, x1) x [y0, y1) of a cell: pixel x belongs to column
// floor((x + 0.5) cols / width), as GridCell says.
cv::Rect CellRect(int cell, int width, int height, int rows, int cols) {
  const int row = cell / cols, col = cell % cols;
  const auto edge = [](int index, int size, int count) {
    // Smallest pixel x with (x + 0.5) count / size >= index.
    return static_cast<int>(std::ceil(static_cast<double>(index) * size / count - 0.5));
  };
  const int x0 = edge(col, width, cols), x1 = edge(col + 1, width, cols);
  const int y0 = edge(row, height, rows), y1 = edge(row + 1, height, rows);
  return {x0, y0, x1 - x0, y1 - y0};
}

// SIFT over `grey` (or its `roi`, with keypoints shifted back), each
// candidate tagged with its cell of the whole image.
std::vector<Candidate> Detect(const cv::Mat& grey, const cv::Rect& roi,
                              const GridSiftOptions& options, double contrast_threshold) {
  cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(0, 3, contrast_threshold, options.edge_threshold, options.sigma);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(grey(roi), cv::noArray(), keypoints, descriptors);
  std::vector<Candidate> candidates;
  candidates.reserve(keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) {
    Candidate candidate;
    candidate.keypoint = keypoints[i];
    // OpenCV 4.6 doubles the image for the first octave with a linear
    // resize (doubled pixel 2x + 1/2 is original x), then reads a keypoint
    // at doubled index i as i / 2: every position comes out 1/4 px too far
    // right and down (OpenCV issue 23123; 4.8 added enable_precise_upscale).
    candidate.keypoint.pt.x += static_cast<float>(roi.x) - kUpscaleBiasPx;
    candidate.keypoint.pt.y += static_cast<float>(roi.y) - kUpscaleBiasPx;
    candidate.cell = GridCell(candidate.keypoint.pt.x, candidate.keypoint.pt.y, grey.cols,
                              grey.rows, options.grid_rows, options.grid_cols);
    candidate.descriptor = descriptors.row(static_cast<int>(i));
    candidates.push_back(std::move(candidate));
  }
  return candidates;
}

// Cells short of min_per_cell are detected again on their own at lower
// contrast thresholds; their candidates are replaced by the richest set.
void FillSparseCells(const cv::Mat& grey, const GridSiftOptions& options,
                     std::vector<std::vector<Candidate>>& by_cell) {
  for (size_t cell = 0; cell < by_cell.size(); ++cell) {
    if (static_cast<int>(by_cell[cell].size()) >= options.min_per_cell) continue;
    const cv::Rect rect = CellRect(static_cast<int>(cell), grey.cols, grey.rows, options.grid_rows,
                                   options.grid_cols);
    // A margin of a quarter cell (at least 16 px) keeps the cell's own
    // keypoints clear of the sub-image border, where SIFT finds none.
    const int margin = std::max(16, std::min(rect.width, rect.height) / 4);
    const cv::Rect roi = cv::Rect(rect.x - margin, rect.y - margin, rect.width + 2 * margin,
                                  rect.height + 2 * margin) &
                         cv::Rect(0, 0, grey.cols, grey.rows);
    for (double threshold = options.contrast_threshold / 2;
         threshold >= options.min_contrast_threshold * (1 - 1e-9); threshold /= 2) {
      std::vector<Candidate> found;
      for (Candidate& candidate : Detect(grey, roi, options, threshold)) {
        if (candidate.cell == static_cast<int>(cell)) found.push_back(std::move(candidate));
      }
      if (found.size() > by_cell[cell].size()) by_cell[cell] = std::move(found);
      if (static_cast<int>(by_cell[cell].size()) >= options.min_per_cell) break;
    }
  }
}

void StoreDescriptor(const cv::Mat& descriptor, bool root_sift, uint8_t* out) {
  const float* d = descriptor.ptr<float>();
  if (!root_sift) {
    for (int i = 0; i < kDescriptorSize; ++i) out[i] = cv::saturate_cast<uint8_t>(d[i]);
    return;
  }
  double l1 = 0.0;
  for (int i = 0; i < kDescriptorSize; ++i) l1 += std::abs(d[i]);
  for (int i = 0; i < kDescriptorSize; ++i) {
    const double unit = l1 > 0.0 ? std::sqrt(std::abs(d[i]) / l1) : 0.0;
    out[i] = static_cast<uint8_t>(std::min(255.0, std::round(512.0 * unit)));
  }
}

}  // namespace

void GridSiftOptions::Check() const {
  CheckOption(grid_rows >= 1 && grid_rows <= 64 && grid_cols >= 1 && grid_cols <= 64,
              "grid_rows and grid_cols must be in [1, 64]");
  CheckOption(min_per_cell >= 0, "min_per_cell must be >= 0");
  CheckOption(max_features >= grid_rows * grid_cols * min_per_cell,
              "max_features must be >= grid_rows * grid_cols * min_per_cell (" +
                  std::to_string(grid_rows * grid_cols * min_per_cell) + ")");
  CheckOption(max_image_size == 0 || max_image_size >= 64,
              "max_image_size must be 0 (keep) or >= 64 px");
  CheckOption(contrast_threshold > 0 && min_contrast_threshold > 0 &&
                  min_contrast_threshold <= contrast_threshold,
              "contrast_threshold and min_contrast_threshold must be > 0, min <= contrast");
  CheckOption(edge_threshold > 1, "edge_threshold must be > 1");
  CheckOption(sigma > 0, "sigma must be > 0");
}

int GridCell(double x, double y, int width, int height, int rows, int cols) {
  const int col = std::clamp(static_cast<int>(std::floor((x + 0.5) * cols / width)), 0, cols - 1);
  const int row = std::clamp(static_cast<int>(std::floor((y + 0.5) * rows / height)), 0, rows - 1);
  return row * cols + col;
}

Features ExtractGridSift(const cv::Mat& image, const GridSiftOptions& options) {
  options.Check();
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw InputError("image", 0, "pixels", "grid SIFT needs an 8-bit grey or BGR image");
  }
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  double scale_x = 1.0, scale_y = 1.0;  // detection pixels per image pixel
  const int longest = std::max(image.cols, image.rows);
  if (options.max_image_size > 0 && longest > options.max_image_size) {
    const double scale = static_cast<double>(options.max_image_size) / longest;
    const cv::Size size(std::max(1, static_cast<int>(std::lround(image.cols * scale))),
                        std::max(1, static_cast<int>(std::lround(image.rows * scale))));
    cv::Mat small;
    cv::resize(grey, small, size, 0.0, 0.0, cv::INTER_AREA);
    grey = small;
    scale_x = static_cast<double>(size.width) / image.cols;
    scale_y = static_cast<double>(size.height) / image.rows;
  }

  const int num_cells = options.grid_rows * options.grid_cols;
  std::vector<std::vector<Candidate>> by_cell(static_cast<size_t>(num_cells));
  for (Candidate& candidate :
       Detect(grey, cv::Rect(0, 0, grey.cols, grey.rows), options, options.contrast_threshold)) {
    by_cell[static_cast<size_t>(candidate.cell)].push_back(std::move(candidate));
  }
  FillSparseCells(grey, options, by_cell);

  // Every cell's strongest min_per_cell, then the strongest of the rest.
  std::vector<Candidate> kept;
  std::vector<Candidate> rest;
  for (std::vector<Candidate>& cell : by_cell) {
    std::sort(cell.begin(), cell.end(), Stronger);
    const size_t guaranteed = std::min(cell.size(), static_cast<size_t>(options.min_per_cell));
    std::move(cell.begin(), cell.begin() + static_cast<std::ptrdiff_t>(guaranteed),
              std::back_inserter(kept));
    std::move(cell.begin() + static_cast<std::ptrdiff_t>(guaranteed), cell.end(),
              std::back_inserter(rest));
  }
  std::sort(rest.begin(), rest.end(), Stronger);
  const size_t budget = static_cast<size_t>(options.max_features) - kept.size();
  std::move(rest.begin(), rest.begin() + static_cast<std::ptrdiff_t>(std::min(budget, rest.size())),
            std::back_inserter(kept));
  std::sort(kept.begin(), kept.end(), [](const Candidate& a, const Candidate& b) {
    return a.cell != b.cell ? a.cell < b.cell : Stronger(a, b);
  });

  Features features;
  features.width = image.cols;
  features.height = image.rows;
  features.descriptors.resize(static_cast<Eigen::Index>(kept.size()), kDescriptorSize);
  for (size_t i = 0; i < kept.size(); ++i) {
    const cv::KeyPoint& k = kept[i].keypoint;
    Keypoint keypoint;
    // Pixel centres at integers in both images: x = (x' + 0.5) / s - 0.5.
    keypoint.x = static_cast<float>((k.pt.x + 0.5) / scale_x - 0.5);
    keypoint.y = static_cast<float>((k.pt.y + 0.5) / scale_y - 0.5);
    keypoint.scale = static_cast<float>(k.size / std::sqrt(scale_x * scale_y));
    keypoint.orientation = static_cast<float>(k.angle * M_PI / 180.0);
    features.keypoints.push_back(keypoint);
    features.cells.push_back(static_cast<uint16_t>(kept[i].cell));
    features.responses.push_back(k.response);
    StoreDescriptor(kept[i].descriptor, options.root_sift,
                    features.descriptors.data() + i * kDescriptorSize);
  }
  return features;
}

}  // namespace bimodal
