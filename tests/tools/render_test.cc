#include "tools/sim/render.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"
#include "tools/sim/scene.h"

namespace bimodal {
namespace {

// Looking from `centre` towards `target`, image y down (world up is +z).
Rigid3d LookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d cam_from_world;
  cam_from_world.row(0) = x;
  cam_from_world.row(1) = z.cross(x);
  cam_from_world.row(2) = z;
  const Eigen::Quaterniond rotation(cam_from_world);
  return {rotation, -(rotation * centre)};
}

Camera TestCamera(bool distorted) {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 500.0;
  camera.fy = 505.0;
  camera.cx = 321.3;
  camera.cy = 238.6;
  if (distorted) camera.distortion = {-0.1, 0.02, 0.001, -0.0008};
  return camera;
}

Texture MakeTexture(const cv::Mat& image, const cv::Mat& alpha = cv::Mat()) {
  Texture texture;
  texture.name = "test";
  texture.image = image;
  texture.alpha = alpha;
  BuildMipmaps(texture);
  return texture;
}

// A quad in the vertical plane through `corner`, `width_m` along `along`
// (horizontal) and `height_m` down.
TexturedQuad Wall(const Eigen::Vector3d& corner, const Eigen::Vector3d& along, double height_m,
                  int texture) {
  TexturedQuad quad;
  quad.corner = corner;
  quad.u_axis = along;
  quad.v_axis = Eigen::Vector3d(0.0, 0.0, -height_m);
  quad.texture = texture;
  return quad;
}

// Intensity-weighted centroid of a bright blob on black in a square window
// of `radius` px, re-centred until it settles.
Eigen::Vector2d BlobCentroid(const cv::Mat& image, Eigen::Vector2d centre, int radius) {
  for (int iteration = 0; iteration < 4; ++iteration) {
    const int cx = static_cast<int>(std::lround(centre.x()));
    const int cy = static_cast<int>(std::lround(centre.y()));
    double sum = 0.0, sum_x = 0.0, sum_y = 0.0;
    for (int y = cy - radius; y <= cy + radius; ++y) {
      for (int x = cx - radius; x <= cx + radius; ++x) {
        const double w = image.at<cv::Vec3b>(y, x)[1];
        sum += w, sum_x += w * x, sum_y += w * y;
      }
    }
    centre = Eigen::Vector2d(sum_x, sum_y) / sum;
  }
  return centre;
}

struct BlobError {
  double max_px = 0.0;
  int blobs = 0;
};

// Gaussian blobs of `sigma` texels on black at `centres`, each drawn within
// 5 sigma of its centre (the blobs are further apart than that).
cv::Mat BlobImage(int size, const std::vector<Eigen::Vector2d>& centres, double sigma) {
  cv::Mat image(size, size, CV_8UC3, cv::Scalar::all(0));
  const int reach = static_cast<int>(std::ceil(5.0 * sigma));
  for (const Eigen::Vector2d& c : centres) {
    const int s0 = std::max(static_cast<int>(c.x()) - reach, 0);
    const int t0 = std::max(static_cast<int>(c.y()) - reach, 0);
    for (int t = t0; t <= std::min(t0 + 2 * reach, size - 1); ++t) {
      for (int s = s0; s <= std::min(s0 + 2 * reach, size - 1); ++s) {
        const double value =
            std::exp(-(Eigen::Vector2d(s, t) - c).squaredNorm() / (2 * sigma * sigma));
        image.at<cv::Vec3b>(t, s) = cv::Vec3b::all(cv::saturate_cast<uchar>(255.0 * value));
      }
    }
  }
  return image;
}

// Renders blobs of `sigma_texels` every `spacing` texels on `quad` (texture
// `size` texels square) and compares each blob's centroid (window of
// `radius_px`) with the projection of its centre by Camera::Project.
BlobError MeasureBlobs(const Camera& camera, const Rigid3d& cam_from_world, TexturedQuad quad,
                       int size, int spacing, double sigma_texels, int radius_px) {
  std::vector<Eigen::Vector2d> centres;
  for (int j = spacing / 2; j < size; j += spacing) {
    for (int i = spacing / 2; i < size; i += spacing) centres.emplace_back(i + 0.3, j - 0.2);
  }
  Scene scene;
  scene.sky_bgr = cv::Vec3b(0, 0, 0);
  scene.textures.push_back(MakeTexture(BlobImage(size, centres, sigma_texels)));
  quad.texture = 0;
  scene.quads.push_back(quad);
  const RenderedView view = Render(scene, camera, cam_from_world, RenderOptions());
  std::vector<Eigen::Vector2d> projected;
  for (const Eigen::Vector2d& c : centres) {
    projected.push_back(
        camera.Project(cam_from_world * quad.PointAtTexel(c.x(), c.y(), scene.textures[0])));
  }
  // Blobs whose window would reach a neighbour (far, foreshortened ones), or
  // the image border, are not measured.
  const int margin = 2 * radius_px + 2;
  BlobError error;
  for (size_t i = 0; i < projected.size(); ++i) {
    const Eigen::Vector2d& expected = projected[i];
    if (expected.x() < margin || expected.y() < margin || expected.x() > camera.width - margin ||
        expected.y() > camera.height - margin) {
      continue;
    }
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < projected.size(); ++j) {
      if (j != i) nearest = std::min(nearest, (projected[j] - expected).norm());
    }
    if (nearest < 2 * radius_px) continue;
    const double e = (BlobCentroid(view.image, expected, radius_px) - expected).norm();
    error.max_px = std::max(error.max_px, e);
    ++error.blobs;
  }
  return error;
}

// The centroid of a Gaussian blob of sigma 1-2.5 px is biased only by the
// change of scale across the blob (perspective and distortion, below 0.03 px
// here) and by 8-bit rounding (below 0.01 px); the issue asks for 0.5 px. A
// half-texel or half-pixel convention error would move the blobs by 0.2 px
// or more, which the 0.1 px bound catches.
constexpr double kBlobTolerancePx = 0.1;

TEST(RenderTest, ObliqueFacadeProjectsLikeTheCamera) {
  // 8 m facade of 1024 texels (8 mm) seen at about 40 degrees from 6-14 m:
  // blobs of 3 texels are 1-2.5 px.
  const TexturedQuad quad = Wall({-2.0, 8.0, 6.0}, {8.0, 0.0, 0.0}, 8.0, 0);
  const Rigid3d cam_from_world = LookAt({-6.0, 0.0, 1.6}, {2.0, 8.0, 3.0});
  for (const bool distorted : {true, false}) {
    const BlobError error =
        MeasureBlobs(TestCamera(distorted), cam_from_world, quad, 1024, 64, 3.0, 9);
    EXPECT_GE(error.blobs, 40) << distorted;
    EXPECT_LT(error.max_px, kBlobTolerancePx) << "distorted " << distorted;
    std::cout << "[ measured ] max blob error " << error.max_px << " px over " << error.blobs
              << " blobs, distorted " << distorted << "\n";
  }
}

TEST(RenderTest, MipmapLevelsKeepTheProjection) {
  // A fronto-parallel quad of 1 cm texels at z = rho f / 100 m: rho texels per
  // px samples levels log2 rho = 1, 2.17, 3 (rho = 2, 4.5, 8). Blobs of 2 rho
  // texels are 2 px on screen and 2 texels at their level.
  const Camera camera = TestCamera(true);
  for (const double rho : {2.0, 4.5, 8.0}) {
    const double z = rho * camera.fx * 0.01;
    const TexturedQuad quad = Wall({-2.56, z, 1.6 + 2.56}, {5.12, 0.0, 0.0}, 5.12, 0);
    const Rigid3d cam_from_world = LookAt({0.1, 0.0, 1.7}, {0.0, 1.0, 1.6});
    const BlobError error =
        MeasureBlobs(camera, cam_from_world, quad, 512, static_cast<int>(16 * rho), 2.0 * rho, 8);
    EXPECT_GE(error.blobs, 9) << rho;
    EXPECT_LT(error.max_px, kBlobTolerancePx) << "rho " << rho;
    std::cout << "[ measured ] max blob error " << error.max_px << " px over " << error.blobs
              << " blobs, " << rho << " texels per px\n";
  }
}

TEST(RenderTest, MipmapsFollowTheLevelCoordinateConvention) {
  // One blob at level-0 (s, t); at level k its centroid must be at
  // (s + 0.5) / 2^k - 0.5. The filter is symmetric about that point, so only
  // sampling and rounding move it (below 0.01 texel for sigma >= 1 texel);
  // cv::pyrDown's convention would be off by 0.25 to 0.44 texel.
  const Eigen::Vector2d blob(45.3, 70.8);
  cv::Mat image = BlobImage(128, {blob}, 8.0).colRange(0, 120).clone();
  const Texture texture =
      MakeTexture(image, cv::Mat(image.rows, image.cols, CV_8UC1, cv::Scalar(255)));
  ASSERT_EQ(texture.levels.size(), 5u);  // 120x128, 60x64, 30x32, 15x16, 8x8
  ASSERT_EQ(texture.alpha_levels.size(), 5u);
  EXPECT_EQ(texture.levels.back().size(), cv::Size(8, 8));
  EXPECT_EQ(texture.alpha_levels.back().size(), cv::Size(8, 8));
  for (size_t k = 1; k + 1 < texture.levels.size(); ++k) {
    cv::Mat channel;
    cv::extractChannel(texture.levels[k], channel, 1);
    const cv::Moments m = cv::moments(channel, false);
    const Eigen::Vector2d expected =
        (blob.array() + 0.5) / std::ldexp(1.0, static_cast<int>(k)) - 0.5;
    EXPECT_NEAR(m.m10 / m.m00, expected.x(), 0.01) << "level " << k;
    EXPECT_NEAR(m.m01 / m.m00, expected.y(), 0.01) << "level " << k;
  }
}

// A scene for the geometric tests: a back wall, a front wall with a
// window-shaped hole (alpha), a car-sized box side, and a ground plane that
// reaches behind the camera, so the near plane clips it. Textures are
// blocks of 8 texels, so that alpha edges are rare.
Scene OcclusionScene() {
  Scene scene;
  cv::Mat checker(64, 64, CV_8UC3);
  for (int t = 0; t < 64; ++t) {
    for (int s = 0; s < 64; ++s) {
      checker.at<cv::Vec3b>(t, s) =
          ((s / 8 + t / 8) % 2) ? cv::Vec3b(200, 180, 160) : cv::Vec3b(40, 60, 80);
    }
  }
  cv::Mat hole(64, 64, CV_8UC1, cv::Scalar(255));
  hole(cv::Rect(16, 16, 24, 32)).setTo(0);
  scene.textures.push_back(MakeTexture(checker));
  scene.textures.push_back(MakeTexture(checker, hole));
  scene.quads.push_back(Wall({-10.0, 20.0, 12.0}, {20.0, 0.0, 0.0}, 12.0, 0));  // back wall
  scene.quads.push_back(Wall({-3.0, 10.0, 5.0}, {6.0, -1.0, 0.0}, 5.0, 1));     // front, holed
  scene.quads.push_back(Wall({1.0, 6.0, 1.5}, {1.0, 4.0, 0.0}, 1.5, 0));        // oblique box side
  TexturedQuad ground;
  ground.corner = {-10.0, -5.0, 0.0};
  ground.u_axis = {20.0, 0.0, 0.0};
  ground.v_axis = {0.0, 25.0, 0.0};
  ground.kind = SurfaceKind::kGround;
  scene.quads.push_back(ground);
  return scene;
}

TEST(RenderTest, SurfacesAndDepthAgreeWithRayCasting) {
  // Every pixel's ray, cast exactly against the quads, must hit the quad the
  // renderer shows there, at the depth it stores. Pixels may differ only on
  // alpha edges (the renderer filters alpha bilinearly, the ray caster takes
  // the texel) and on quad edges where a pixel centre lies within float
  // rounding of the boundary: at most 0.5% of pixels. Depths agree to float
  // precision (relative 1e-6).
  const Scene scene = OcclusionScene();
  const Camera camera = TestCamera(true);
  const Rigid3d cam_from_world = LookAt({0.3, 0.0, 1.6}, {0.0, 10.0, 1.2});
  // The lowest rays meet the ground 3.1 m away: a near plane at 4 m clips
  // the bottom rows.
  RenderOptions options;
  options.near_m = 4.0;
  const RenderedView view = Render(scene, camera, cam_from_world, options);
  const Eigen::Vector3d centre = CameraCenterInWorld(cam_from_world);
  const Eigen::Matrix3d world_from_cam = cam_from_world.rotation.toRotationMatrix().transpose();
  int mismatches = 0, clipped = 0;
  std::vector<int> seen(scene.quads.size() + 1, 0);
  double worst_depth = 0.0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector2d normalized = camera.PixelToNormalized(Eigen::Vector2d(x, y));
      const Eigen::Vector3d ray_in_cam(normalized.x(), normalized.y(), 1.0);
      std::optional<RayHit> hit = CastRay(scene, centre, world_from_cam * ray_in_cam);
      // z of a hit along the ray (x, y, 1) t is t / |(x, y, 1)|.
      const auto z_of = [&](const RayHit& h) { return h.distance / ray_in_cam.norm(); };
      if (hit && z_of(*hit) < options.near_m) {
        // In front of the near plane: the renderer shows what lies beyond
        // (here the sky), never the clipped surface.
        ++clipped;
        if (view.surface.at<int>(y, x) == hit->quad || view.depth.at<float>(y, x) < options.near_m)
          ++mismatches;
        continue;
      }
      const int expected = hit ? hit->quad : -1;
      const int actual = view.surface.at<int>(y, x);
      ++seen[actual + 1];
      if (actual != expected) {
        ++mismatches;
        continue;
      }
      const float depth = view.depth.at<float>(y, x);
      if (!hit) {
        EXPECT_TRUE(std::isinf(depth));
        continue;
      }
      worst_depth = std::max(worst_depth, std::abs(depth - z_of(*hit)) / z_of(*hit));
    }
  }
  const int pixels = camera.width * camera.height;
  EXPECT_LT(mismatches, pixels / 200);
  EXPECT_LT(worst_depth, 1e-6);
  // The scene is what it is meant to be: sky, every quad seen, and the
  // ground clipped by the near plane at the bottom of the image.
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_GT(seen[i], pixels / 200) << "surface " << i - 1;
  EXPECT_GT(clipped, 0);
  std::cout << "[ measured ] " << mismatches << " of " << pixels
            << " pixels differ from the ray caster, " << clipped
            << " clipped by the near plane, worst relative depth error " << worst_depth << "\n";
}

TEST(RenderTest, VisibilityFollowsOcclusionAndTheImage) {
  const Scene scene = OcclusionScene();
  const Camera camera = TestCamera(true);
  const Rigid3d cam_from_world = LookAt({0.3, 0.0, 1.6}, {0.0, 10.0, 1.2});
  // The hole spans texels 16-40 across and 16-48 down: its centre is
  // texel (28, 32), at a = 0.445, b = 0.508 of the front wall.
  const TexturedQuad& front = scene.quads[1];
  const Eigen::Vector3d hole_centre = front.PointAtTexel(28.0, 32.0, scene.textures[1]);
  const Eigen::Vector3d on_front = front.PointAtTexel(4.0, 4.0, scene.textures[1]);
  EXPECT_TRUE(IsPointVisible(scene, camera, cam_from_world, on_front));
  const Eigen::Vector3d centre = CameraCenterInWorld(cam_from_world);
  // Through the hole onto the back wall (y = 20).
  const Eigen::Vector3d through = hole_centre - centre;
  const Eigen::Vector3d behind_hole = centre + through * ((20.0 - centre.y()) / through.y());
  EXPECT_TRUE(IsPointVisible(scene, camera, cam_from_world, behind_hole));
  // The back wall behind the opaque part of the front wall is hidden.
  const Eigen::Vector3d behind_front =
      centre + (on_front - centre) * ((20.0 - centre.y()) / (on_front - centre).y());
  EXPECT_FALSE(IsPointVisible(scene, camera, cam_from_world, behind_front));
  // The hole itself holds no surface, and a point 5 cm off a surface is not it.
  EXPECT_FALSE(IsPointVisible(scene, camera, cam_from_world, hole_centre));
  EXPECT_FALSE(
      IsPointVisible(scene, camera, cam_from_world, on_front - 0.05 * through.normalized()));
  // Behind the camera, and outside the image.
  EXPECT_FALSE(IsPointVisible(scene, camera, cam_from_world, {0.3, -5.0, 0.0}));
  EXPECT_FALSE(IsPointVisible(scene, camera, cam_from_world, {-10.0, 20.0, 11.9}));
  // An extra quad (an occluder, a person 2 m ahead on the line of sight)
  // hides the point on the front wall; moved aside, it does not.
  const Eigen::Vector3d sight = (on_front - centre).normalized();
  const Eigen::Vector3d side = sight.cross(Eigen::Vector3d::UnitZ()).normalized();
  TexturedQuad person =
      Wall(centre + 2.0 * sight - 0.3 * side + Eigen::Vector3d(0.0, 0.0, 1.0), 0.6 * side, 2.0, 0);
  person.kind = SurfaceKind::kPerson;
  std::vector<TexturedQuad> occluders{person};
  EXPECT_FALSE(IsPointVisible(scene, camera, cam_from_world, on_front, 0.01, &occluders));
  occluders[0].corner += 2.0 * side;
  EXPECT_TRUE(IsPointVisible(scene, camera, cam_from_world, on_front, 0.01, &occluders));
}

// A vertical dark-bright edge seen fronto-parallel, magnified: the standard deviation (px) of the
// horizontal derivative of the row profile through the image centre, i.e. the edge's blur.
double EdgeSpreadPx(const RenderOptions& options) {
  cv::Mat texture(64, 256, CV_8UC3, cv::Scalar::all(20));
  texture.colRange(128, 256).setTo(cv::Scalar::all(230));
  Scene scene;
  scene.textures.push_back(MakeTexture(texture));
  Camera camera = TestCamera(false);
  // Texels of 1 cm at z = 1.28 m: 0.01 * 500 / 1.28 = 3.9 px per texel; the
  // quad is wider than the view, so only the edge in the middle is seen.
  scene.quads.push_back(Wall({-1.28, 1.28, 1.6 + 0.32}, {2.56, 0.0, 0.0}, 0.64, 0));
  const Rigid3d cam_from_world = LookAt({0.0, 0.0, 1.6}, {0.0, 1.0, 1.6});
  const RenderedView view = Render(scene, camera, cam_from_world, options);
  cv::Mat grey;
  cv::cvtColor(view.image, grey, cv::COLOR_BGR2GRAY);
  double sum = 0.0, sum_x = 0.0, sum_xx = 0.0;
  const int y = static_cast<int>(camera.cy);
  for (int x = 200; x < 440; ++x) {
    const double d = grey.at<uchar>(y, x + 1) - grey.at<uchar>(y, x);
    sum += d, sum_x += d * (x + 0.5), sum_xx += d * (x + 0.5) * (x + 0.5);
  }
  const double mean = sum_x / sum;
  return std::sqrt(sum_xx / sum - mean * mean);
}

TEST(RenderTest, BlursAddTheirVarianceToAnEdge) {
  // Blurs convolve: the edge's spread adds in quadrature sigma^2 for the
  // Gaussian and L^2 / 12 for the box of length L. The unblurred edge (the
  // bilinear texel interpolation) is about 1 px wide; 8-bit rounding of the
  // profile allows 0.1 px.
  const double sharp = EdgeSpreadPx(RenderOptions());
  RenderOptions gaussian;
  gaussian.blur_sigma_px = 3.0;
  RenderOptions motion;
  motion.motion_blur_px = 7.5;
  const double blurred = EdgeSpreadPx(gaussian);
  const double moved = EdgeSpreadPx(motion);
  EXPECT_NEAR(blurred, std::hypot(sharp, 3.0), 0.1);
  EXPECT_NEAR(moved, std::sqrt(sharp * sharp + 7.5 * 7.5 / 12.0), 0.1);
  std::cout << "[ measured ] edge spread " << sharp << " px sharp, " << blurred
            << " px with sigma 3 (expected " << std::hypot(sharp, 3.0) << "), " << moved
            << " px with motion 7.5 (expected " << std::sqrt(sharp * sharp + 7.5 * 7.5 / 12.0)
            << ")\n";
}

// A view filled by one grey texture.
cv::Mat GreyView(uchar grey, const RenderOptions& options) {
  Scene scene;
  scene.textures.push_back(MakeTexture(cv::Mat(16, 16, CV_8UC3, cv::Scalar::all(grey))));
  scene.quads.push_back(Wall({-50.0, 10.0, 50.0}, {100.0, 0.0, 0.0}, 100.0, 0));
  return Render(scene, TestCamera(true), LookAt({0.0, 0.0, 1.6}, {0.0, 1.0, 1.6}), options).image;
}

TEST(RenderTest, ExposureAndGammaMapIntensities) {
  RenderOptions options;
  options.exposure_gain = 0.5;
  EXPECT_EQ(GreyView(200, options).at<cv::Vec3b>(100, 100), cv::Vec3b::all(100));
  options.exposure_gain = 2.0;
  EXPECT_EQ(GreyView(200, options).at<cv::Vec3b>(100, 100), cv::Vec3b::all(255));  // saturates
  options.exposure_gain = 1.0;
  options.gamma = 2.2;
  const uchar expected = cv::saturate_cast<uchar>(255.0 * std::pow(60.0 / 255.0, 1.0 / 2.2));
  const cv::Mat image = GreyView(60, options);
  EXPECT_EQ(cv::countNonZero(image.reshape(1) != expected), 0);
}

TEST(RenderTest, NoiseHasItsSigmaAndFollowsTheSeed) {
  // 921600 samples of N(0, 5) rounded to integers: variance 25 + 1/12, so the
  // standard deviation is 5.008 with a standard error of 0.004; the mean's is
  // 0.005. Bounds of 0.03 are more than 5 standard errors.
  RenderOptions options;
  options.noise_sigma = 5.0;
  options.noise_seed = 7;
  const cv::Mat noisy = GreyView(128, options);
  cv::Mat difference;
  noisy.convertTo(difference, CV_64FC3, 1.0, -128.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(difference.reshape(1), mean, stddev);
  EXPECT_NEAR(mean[0], 0.0, 0.03);
  EXPECT_NEAR(stddev[0], std::sqrt(25.0 + 1.0 / 12.0), 0.03);
  // Same seed, same bytes; another seed, other noise; neighbouring pixels
  // uncorrelated (|r| below 0.01, 9 standard errors of 1/sqrt(N)).
  EXPECT_EQ(cv::norm(noisy, GreyView(128, options), cv::NORM_INF), 0.0);
  options.noise_seed = 8;
  const cv::Mat other = GreyView(128, options);
  EXPECT_GT(cv::countNonZero(noisy.reshape(1) != other.reshape(1)), 800000);
  cv::Mat left = difference.colRange(0, difference.cols - 1).clone();
  cv::Mat right = difference.colRange(1, difference.cols).clone();
  const double r =
      left.reshape(1).dot(right.reshape(1)) /
      std::sqrt(left.reshape(1).dot(left.reshape(1)) * right.reshape(1).dot(right.reshape(1)));
  EXPECT_LT(std::abs(r), 0.01);
}

TEST(RenderTest, SameSceneSameBytes) {
  const Scene scene = OcclusionScene();
  RenderOptions options;
  options.blur_sigma_px = 0.8;
  options.noise_sigma = 2.0;
  options.noise_seed = 3;
  const Rigid3d cam_from_world = LookAt({0.3, 0.0, 1.6}, {0.0, 10.0, 1.2});
  const RenderedView a = Render(scene, TestCamera(true), cam_from_world, options);
  const RenderedView b = Render(scene, TestCamera(true), cam_from_world, options);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(a.surface != b.surface), 0);
  EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);
}

TEST(RenderTest, RefusesBadScenesAndOptions) {
  Scene scene = OcclusionScene();
  const Rigid3d cam_from_world = LookAt({0.3, 0.0, 1.6}, {0.0, 10.0, 1.2});
  scene.quads[2].texture = 5;
  testing::ExpectInputError(
      [&] { Render(scene, TestCamera(false), cam_from_world, RenderOptions()); }, "scene", 0,
      "quads[2].texture", "no texture 5");
  scene.quads[2].texture = 0;
  scene.textures[0].levels.clear();
  testing::ExpectInputError(
      [&] { Render(scene, TestCamera(false), cam_from_world, RenderOptions()); }, "test", 0,
      "quads[0].texture", "mipmaps not built");
  RenderOptions options;
  options.near_m = 0.0;
  EXPECT_THROW(Render(OcclusionScene(), TestCamera(false), cam_from_world, options), ConfigError);
}

}  // namespace
}  // namespace bimodal
