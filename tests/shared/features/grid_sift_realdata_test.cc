// Grid SIFT on real sequences (../shared/data/vision): every cell with
// texture holds at least 12 features.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/features/grid_sift.h"
#include "tests/helpers/test_data.h"

namespace bimodal {
namespace {

// The share of a cell's pixels where the image has structure at SIFT's
// finest scale: |difference of Gaussians (sigma 1.6 and 2.26)| above 2 grey
// levels, about SIFT's own default contrast threshold (0.04 / 3 of the
// 0-255 range is 3.4 levels of DoG). Sky, blank walls and blurred areas have
// almost none; a cell counts as textured from 5% up. The fewest features of
// any cell, textured or not, is printed too.
std::vector<double> TexturedShare(const cv::Mat& grey, int rows, int cols) {
  cv::Mat a, b;
  grey.convertTo(a, CV_32F);
  cv::GaussianBlur(a, b, cv::Size(0, 0), 1.6 * std::sqrt(2.0));
  cv::GaussianBlur(a, a, cv::Size(0, 0), 1.6);
  const cv::Mat structured = cv::abs(a - b) > 2.0;
  std::vector<double> share(static_cast<size_t>(rows * cols), 0.0);
  for (int y = 0; y < grey.rows; ++y) {
    for (int x = 0; x < grey.cols; ++x) {
      if (structured.at<uint8_t>(y, x))
        share[GridCell(x, y, grey.cols, grey.rows, rows, cols)] += 1;
    }
  }
  for (double& s : share) s /= static_cast<double>(grey.total()) / (rows * cols);
  return share;
}

void CheckSequence(const std::string& folder, int step, int max_image_size) {
  std::vector<std::string> images;
  for (const auto& entry : std::filesystem::directory_iterator(testing::DataPath(folder))) {
    images.push_back(entry.path().string());
  }
  std::sort(images.begin(), images.end());
  GridSiftOptions options;
  options.max_image_size = max_image_size;
  int cells = 0, textured = 0, short_textured = 0, fewest = 1 << 30;
  for (size_t i = 0; i < images.size(); i += static_cast<size_t>(step)) {
    const cv::Mat image = cv::imread(images[i], cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << images[i];
    const Features features = ExtractGridSift(image, options);
    std::vector<int> counts(16, 0);
    for (const uint16_t cell : features.cells) ++counts[cell];
    cv::Mat detection = image;
    if (max_image_size > 0) {
      const double s = static_cast<double>(max_image_size) / std::max(image.cols, image.rows);
      cv::resize(image, detection, cv::Size(), s, s, cv::INTER_AREA);
    }
    const std::vector<double> share = TexturedShare(detection, 4, 4);
    for (int c = 0; c < 16; ++c) {
      ++cells;
      fewest = std::min(fewest, counts[c]);
      if (share[c] < 0.05) continue;
      ++textured;
      if (counts[c] < 12) ++short_textured;
      EXPECT_GE(counts[c], 12) << images[i] << " cell " << c << " (textured share " << share[c]
                               << ")";
    }
  }
  std::cout << "[ measured ] " << folder << " (max image size " << max_image_size
            << "): " << textured << " of " << cells << " cells textured, " << short_textured
            << " of them short of 12; fewest features in any cell: " << fewest << "\n";
}

TEST(GridSiftRealDataTest, LundCellsHoldTwelveWhereTextured) {
  BIMODAL_REQUIRE_DATA("vision/lund/images");
  CheckSequence("vision/lund/images", 1, 0);  // all 29, 1024 x 768
}

TEST(GridSiftRealDataTest, FountainCellsHoldTwelveWhereTextured) {
  BIMODAL_REQUIRE_DATA("vision/fountain-P11/images");
  CheckSequence("vision/fountain-P11/images", 1, 1536);  // all 11 at half size
  CheckSequence("vision/fountain-P11/images", 5, 0);     // 3 at full size (4 s each)
}

}  // namespace
}  // namespace bimodal
