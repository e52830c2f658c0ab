// SIFT on a grid (paper 3.1 and 4): the image is divided into rows x cols
// cells (4 x 4 = 16 in the paper) and each cell keeps at least
// `min_per_cell` features (12 in the paper) wherever it has texture, so that
// the features are spread over the whole image, not crowded where contrast is
// highest. The mapper and the localizer use this very code.
//
// How: OpenCV's SIFT over the whole image, each keypoint assigned to the cell
// holding its centre; a cell with fewer than `min_per_cell` is detected again
// on its own (with a margin) at successively lower contrast thresholds, down
// to `min_contrast_threshold`, below which a cell is taken to be textureless
// and left with what it has (no noise features are invented). Then the cap:
// every cell keeps its `min_per_cell` strongest, and the remaining budget
// goes to the strongest of the rest, image-wide.
//
// Descriptors are bytes: SIFT as OpenCV computes it (already 512 x the unit
// vector, clipped at 255), or RootSIFT (Arandjelovic and Zisserman 2012: L1
// normalised, square-rooted, so that Euclidean distance compares Hellinger
// kernels), quantised as COLMAP does: min(255, round(512 x the unit vector)).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/map/map.h"

namespace bimodal {

struct GridSiftOptions {
  int grid_rows = 4;
  int grid_cols = 4;
  int min_per_cell = 12;
  int max_features = 4096;  // total cap, at least grid_rows * grid_cols * min_per_cell
  bool root_sift = true;
  int max_image_size = 0;            // longest side in pixels before detection; 0 keeps the size
  double contrast_threshold = 0.04;  // OpenCV's default
  double min_contrast_threshold = 0.005;  // lowest a sparse cell is retried at
  double edge_threshold = 10.0;
  double sigma = 1.6;

  void Check() const;  // throws ConfigError naming the field
};

struct Features {
  int width = 0;  // of the image given (keypoints are in its pixels)
  int height = 0;
  std::vector<Keypoint> keypoints;  // sorted by cell, then by decreasing response
  DescriptorMatrix descriptors;     // keypoints.size() x 128
  std::vector<uint16_t> cells;      // cell of each keypoint: row * grid_cols + col
  std::vector<float> responses;     // SIFT's contrast response of each keypoint
};

// The cell (row * cols + col) that pixel (x, y) of a width x height image
// lies in; pixel centres at integers, as everywhere in the project.
int GridCell(double x, double y, int width, int height, int rows, int cols);

// Grid SIFT of an 8-bit grey or BGR image. Deterministic: the same image and
// options give the same features. Keypoints are in the pixels of `image`
// even when it was downscaled for detection (max_image_size).
Features ExtractGridSift(const cv::Mat& image, const GridSiftOptions& options);

}  // namespace bimodal
