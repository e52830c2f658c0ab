#include "shared/features/grid_sift.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shared/util/error.h"

namespace bimodal {
namespace {

// Band-limited noise (blurred white noise, seeded): corners and blobs
// everywhere. Cell (1, 1) of the 4 x 4 grid is flat (no texture at all) and
// cell (2, 3) has a tenth of the contrast, too little for SIFT's default
// threshold.
cv::Mat TestImage(int width, int height) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(12345);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::normalize(noise, noise, 0.0, 1.0, cv::NORM_MINMAX);
  cv::Mat image;
  noise.convertTo(image, CV_8U, 220.0, 20.0);
  const auto cell = [&](int row, int col) {
    return cv::Rect(col * width / 4, row * height / 4, width / 4, height / 4);
  };
  // The flat area reaches 24 px beyond the cell, so that no keypoint at
  // the texture's edge has its centre inside the cell.
  image(cell(1, 1) + cv::Size(48, 48) - cv::Point(24, 24)).setTo(128);
  cv::Mat faint;
  image(cell(2, 3)).convertTo(faint, CV_8U, 0.1, 115.0);
  faint.copyTo(image(cell(2, 3)));
  return image;
}

std::vector<int> CellCounts(const Features& features, int cells) {
  std::vector<int> counts(static_cast<size_t>(cells), 0);
  for (const uint16_t cell : features.cells) ++counts[cell];
  return counts;
}

TEST(GridSiftTest, EveryTexturedCellGetsItsMinimumAndAFlatOneNone) {
  const cv::Mat image = TestImage(640, 480);
  GridSiftOptions options;
  const Features features = ExtractGridSift(image, options);
  ASSERT_EQ(features.keypoints.size(), features.cells.size());
  ASSERT_EQ(features.descriptors.rows(), static_cast<Eigen::Index>(features.keypoints.size()));
  const std::vector<int> counts = CellCounts(features, 16);
  for (int cell = 0; cell < 16; ++cell) {
    if (cell == 5) {
      EXPECT_EQ(counts[cell], 0) << "the flat cell";  // no invented features
    } else {
      EXPECT_GE(counts[cell], 12) << "cell " << cell;
    }
  }
  // The faint cell was filled by the lower thresholds: without them (the
  // floor at the default threshold) it has fewer than 12.
  options.min_contrast_threshold = options.contrast_threshold;
  EXPECT_LT(CellCounts(ExtractGridSift(image, options), 16)[11], 12);
  // Each keypoint lies in the cell it is filed under; cells in order.
  for (size_t i = 0; i < features.keypoints.size(); ++i) {
    EXPECT_EQ(GridCell(features.keypoints[i].x, features.keypoints[i].y, 640, 480, 4, 4),
              features.cells[i]);
    if (i > 0) {
      EXPECT_LE(features.cells[i - 1], features.cells[i]);
    }
  }
}

TEST(GridSiftTest, TheCapKeepsEveryCellsMinimumThenTheStrongest) {
  const cv::Mat image = TestImage(640, 480);
  GridSiftOptions options;
  options.max_features = 16 * 12 + 40;
  const Features capped = ExtractGridSift(image, options);
  EXPECT_EQ(capped.keypoints.size(), static_cast<size_t>(options.max_features));
  const std::vector<int> counts = CellCounts(capped, 16);
  for (int cell = 0; cell < 16; ++cell) {
    if (cell != 5) {
      EXPECT_GE(counts[cell], 12) << "cell " << cell;
    }
  }
  // Beyond its minimum, a keypoint is kept only if no dropped one is
  // stronger: the weakest extra kept is at least the strongest extra dropped.
  options.max_features = 100000;
  const Features all = ExtractGridSift(image, options);
  ASSERT_GT(all.keypoints.size(), capped.keypoints.size());
  std::vector<std::vector<float>> all_by_cell(16), capped_by_cell(16);
  for (size_t i = 0; i < all.cells.size(); ++i)
    all_by_cell[all.cells[i]].push_back(all.responses[i]);
  for (size_t i = 0; i < capped.cells.size(); ++i) {
    capped_by_cell[capped.cells[i]].push_back(capped.responses[i]);
  }
  float weakest_extra_kept = 1e9f, strongest_extra_dropped = 0.0f;
  for (int cell = 0; cell < 16; ++cell) {
    const std::vector<float>& a = all_by_cell[cell];  // strongest first
    const size_t kept = capped_by_cell[cell].size();
    ASSERT_LE(kept, a.size());
    for (size_t j = 0; j < kept; ++j) EXPECT_EQ(capped_by_cell[cell][j], a[j]);
    if (kept > 12) weakest_extra_kept = std::min(weakest_extra_kept, a[kept - 1]);
    if (kept < a.size()) strongest_extra_dropped = std::max(strongest_extra_dropped, a[kept]);
  }
  EXPECT_GE(weakest_extra_kept, strongest_extra_dropped);
}

TEST(GridSiftTest, DescriptorsAreQuantisedUnitVectors) {
  // Bytes are round(512 x a unit vector): the norm of bytes / 512 is 1 up to
  // the rounding (at most 0.5 / 512 per element: below 0.012 for 128) and,
  // for SIFT, OpenCV's float rounding.
  const cv::Mat image = TestImage(640, 480);
  for (const bool root : {true, false}) {
    GridSiftOptions options;
    options.root_sift = root;
    const Features features = ExtractGridSift(image, options);
    ASSERT_GT(features.keypoints.size(), 100u);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < features.descriptors.rows(); ++i) {
      const double norm = features.descriptors.row(i).cast<double>().norm() / 512.0;
      worst = std::max(worst, std::abs(norm - 1.0));
    }
    EXPECT_LT(worst, 0.012) << (root ? "RootSIFT" : "SIFT");
  }
}

TEST(GridSiftTest, DownscaledDetectionReportsFullResolutionPixels) {
  // Dark Gaussian blobs (sigma 4 px) on white at known centres: SIFT finds
  // each at its centre. At half resolution, mapped back through
  // x = (x' + 0.5) / s - 0.5, the centres must agree as well: a half-pixel
  // convention error would shift them by 0.5 px.
  cv::Mat image(480, 640, CV_8U, cv::Scalar(255));
  std::vector<cv::Point2d> centres;
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < 8; ++i) centres.emplace_back(40.3 + 80 * i, 40.7 + 80 * j);
  }
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      double value = 255.0;
      for (const cv::Point2d& c : centres) {
        const double d2 = (x - c.x) * (x - c.x) + (y - c.y) * (y - c.y);
        if (d2 < 400.0) value -= 200.0 * std::exp(-d2 / 32.0);
      }
      image.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(value);
    }
  }
  for (const int max_size : {0, 320}) {
    GridSiftOptions options;
    options.min_per_cell = 0;
    options.max_image_size = max_size;
    const Features features = ExtractGridSift(image, options);
    std::vector<double> errors;
    for (const cv::Point2d& c : centres) {
      double best = 1e9;
      for (const Keypoint& k : features.keypoints)
        best = std::min(best, std::hypot(k.x - c.x, k.y - c.y));
      errors.push_back(best);
    }
    std::sort(errors.begin(), errors.end());
    EXPECT_LT(errors[errors.size() / 2], 0.2) << "max_image_size " << max_size;
    EXPECT_LT(errors[errors.size() * 9 / 10], 0.5) << "max_image_size " << max_size;
    EXPECT_EQ(features.width, 640);
  }
}

TEST(GridSiftTest, SameImageSameFeatures) {
  const cv::Mat image = TestImage(400, 300);
  const Features a = ExtractGridSift(image, GridSiftOptions());
  const Features b = ExtractGridSift(image, GridSiftOptions());
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  EXPECT_TRUE(a.descriptors == b.descriptors);
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    EXPECT_EQ(a.keypoints[i].x, b.keypoints[i].x);
    EXPECT_EQ(a.keypoints[i].y, b.keypoints[i].y);
  }
}

TEST(GridSiftTest, RefusesBadInputAndOptions) {
  EXPECT_THROW(ExtractGridSift(cv::Mat(), GridSiftOptions()), InputError);
  EXPECT_THROW(ExtractGridSift(cv::Mat(10, 10, CV_32F), GridSiftOptions()), InputError);
  GridSiftOptions options;
  options.max_features = 100;  // below 16 x 12
  EXPECT_THROW(options.Check(), ConfigError);
  options = GridSiftOptions();
  options.grid_rows = 0;
  EXPECT_THROW(options.Check(), ConfigError);
  options = GridSiftOptions();
  options.min_contrast_threshold = 0.1;
  EXPECT_THROW(options.Check(), ConfigError);
  // A tiny image is valid: whatever SIFT finds, no crash.
  EXPECT_NO_THROW(ExtractGridSift(cv::Mat(8, 8, CV_8U, cv::Scalar(0)), GridSiftOptions()));
}

TEST(GridCellTest, SplitsPixelsEvenly) {
  EXPECT_EQ(GridCell(0, 0, 640, 480, 4, 4), 0);
  EXPECT_EQ(GridCell(639, 479, 640, 480, 4, 4), 15);
  EXPECT_EQ(GridCell(159, 0, 640, 480, 4, 4), 0);  // pixels 0-159: column 0
  EXPECT_EQ(GridCell(160, 0, 640, 480, 4, 4), 1);
  EXPECT_EQ(GridCell(0, 120, 640, 480, 4, 4), 4);
  EXPECT_EQ(GridCell(-3, 500, 640, 480, 4, 4), 12);  // clamped
}

}  // namespace
}  // namespace bimodal
