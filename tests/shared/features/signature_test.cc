#include "shared/features/signature.h"

#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shared/util/error.h"

namespace bimodal {
namespace {

// Blurred white noise from `seed`: a textured scene; another seed is
// another place.
cv::Mat Place(uint64_t seed, int width, int height) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.5);
  cv::normalize(noise, noise, 0.0, 255.0, cv::NORM_MINMAX);
  cv::Mat image;
  noise.convertTo(image, CV_8U);
  return image;
}

std::vector<uint8_t> SignatureOf(const cv::Mat& image, const SignatureOptions& options) {
  return ComputeSignature(ExtractGridSift(image, GridSiftOptions()), 16, options);
}

TEST(SignatureTest, TheSamePlaceIsNearerThanAnother) {
  // A view moved by 12 px (under a tenth of a cell) shares most features,
  // cell by cell; another place shares none beyond chance.
  const cv::Mat wide = Place(1, 700, 500);
  const cv::Mat view = wide(cv::Rect(20, 10, 640, 480)).clone();
  const cv::Mat moved = wide(cv::Rect(32, 18, 640, 480)).clone();
  const cv::Mat other = Place(2, 640, 480);
  for (const SignatureKind kind : {SignatureKind::kWords, SignatureKind::kGist}) {
    SignatureOptions options;
    options.kind = kind;
    const std::vector<uint8_t> a = SignatureOf(view, options);
    ASSERT_EQ(a.size(), static_cast<size_t>(16 * options.BytesPerCell()));
    EXPECT_EQ(SignatureDistance(a, SignatureOf(view, options)), 0);
    const int near = SignatureDistance(a, SignatureOf(moved, options));
    const int far = SignatureDistance(a, SignatureOf(other, options));
    EXPECT_LT(near, far) << static_cast<int>(kind);
    EXPECT_LE(SignatureDistanceAnyCell(a, SignatureOf(moved, options), 16), near);
  }
}

TEST(SignatureTest, ATurnedViewIsNearUpToRotation) {
  // The same view turned by 90, 180 and 270 degrees. Cell by cell it is as
  // far as another place (measured 98-99% of that distance); up to rotation
  // it is about half as far (45-55%). Not zero: SIFT's descriptors are
  // rotation invariant only up to the pyramid's resampling, which a turn
  // shifts by a pixel, and sign projections flip a bit for a small change.
  // A 640 x 480 frame's 4 x 4 cells map exactly onto the turned frame's.
  const cv::Mat view = Place(1, 700, 500)(cv::Rect(20, 10, 640, 480)).clone();
  const SignatureOptions options;
  const std::vector<uint8_t> a = SignatureOf(view, options);
  const int far = SignatureDistance(a, SignatureOf(Place(2, 640, 480), options));
  EXPECT_EQ(SignatureDistanceUpToRotation(a, a, 4, 4), 0);
  for (const cv::RotateFlags turn :
       {cv::ROTATE_90_CLOCKWISE, cv::ROTATE_180, cv::ROTATE_90_COUNTERCLOCKWISE}) {
    cv::Mat turned_image;
    cv::rotate(view, turned_image, turn);
    const std::vector<uint8_t> turned = SignatureOf(turned_image, options);
    EXPECT_GT(SignatureDistance(a, turned), 0.9 * far) << turn;
    const int up_to_rotation = SignatureDistanceUpToRotation(a, turned, 4, 4);
    EXPECT_LT(up_to_rotation, 0.6 * far) << turn;
    EXPECT_EQ(SignatureDistanceUpToRotation(turned, a, 4, 4), up_to_rotation) << turn;
  }
  // On a grid that is not square only the half turn is tried.
  cv::Mat half_turn_image;
  cv::rotate(view, half_turn_image, cv::ROTATE_180);
  const std::vector<uint8_t> half_turn = SignatureOf(half_turn_image, options);
  EXPECT_EQ(SignatureDistanceUpToRotation(a, half_turn, 2, 8),
            SignatureDistanceUpToRotation(a, half_turn, 4, 4));
}

TEST(SignatureTest, WordsAreTheFixedProjectionsOfEachFeature) {
  // One feature: exactly one word bit, in its own cell; no feature, no bit.
  Features features;
  features.keypoints.push_back({10.0f, 10.0f, 2.0f, 0.0f});
  features.cells.push_back(5);
  features.responses.push_back(1.0f);
  features.descriptors = DescriptorMatrix::Constant(1, 128, 40);
  SignatureOptions options;
  const std::vector<uint8_t> signature = ComputeSignature(features, 16, options);
  int bits = 0, bits_in_cell = 0;
  for (size_t i = 0; i < signature.size(); ++i) {
    const int count = __builtin_popcount(signature[i]);
    bits += count;
    if (i / static_cast<size_t>(options.BytesPerCell()) == 5) bits_in_cell += count;
  }
  EXPECT_EQ(bits, 1);
  EXPECT_EQ(bits_in_cell, 1);
  EXPECT_EQ(ComputeSignature(Features(), 16, options), std::vector<uint8_t>(signature.size(), 0));
}

TEST(SignatureTest, RefusesBadOptionsAndMismatchedSignatures) {
  SignatureOptions options;
  options.word_bits = 20;
  EXPECT_THROW(options.Check(), ConfigError);
  EXPECT_THROW(SignatureDistance({1, 2}, {1}), ConfigError);
  EXPECT_THROW(SignatureDistanceAnyCell({1, 2, 3}, {1, 2, 3}, 2), ConfigError);
  EXPECT_THROW(SignatureDistanceUpToRotation({1, 2}, {1}, 1, 1), ConfigError);
  EXPECT_THROW(SignatureDistanceUpToRotation({1, 2, 3}, {1, 2, 3}, 2, 1), ConfigError);
}

}  // namespace
}  // namespace bimodal
