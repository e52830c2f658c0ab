// The renderer casts, in effect, one ray per output pixel: each pixel's
// undistorted normalized coordinate (Camera::PixelToNormalized, cached per
// camera) is intersected exactly with the plane of every quad that may cover
// it. For a quad X = P0 + a U + b V in the camera frame, the matrix
// [U V P0]^-1 maps a normalized coordinate (x, y, 1) to (a, b, 1) / z, so the
// texture coordinate, the coverage test and the depth at a pixel centre cost
// three dot products and one division, with no resampling step: the
// distortion is exact at every pixel and colour is interpolated once
// (trilinearly, from the two mipmap levels that match the pixel's
// footprint). Quads are culled per 16 x 16 tile against the near-clipped
// projection of the quad.
#include "tools/sim/render.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

#include "shared/util/error.h"
#include "shared/util/random.h"

namespace bimodal {
namespace {

constexpr int kTileSize = 16;  // pixels: culling granularity

// Per camera: the normalized coordinate of every pixel centre, and per tile
// the bounding box of its pixels' coordinates and the local Jacobian
// d(normalized) / d(pixel) (for choosing mipmap levels).
struct PixelRays {
  struct Tile {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixel range [x0, x1) x [y0, y1)
    double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
    Eigen::Matrix2d normalized_from_pixel = Eigen::Matrix2d::Identity();
  };
  int width = 0;
  std::vector<float> xy;  // x, y per pixel, row-major
  std::vector<Tile> tiles;
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;  // over all pixels
};

Eigen::Vector2d RayAt(const PixelRays& rays, int x, int y) {
  const float* xy = rays.xy.data() + 2 * (static_cast<size_t>(y) * rays.width + x);
  return {xy[0], xy[1]};
}

// The Jacobian by central differences at the tile's centre pixel: the
// distortion varies slowly over a tile, and the level choice it feeds is a
// rounding of log2 anyway.
Eigen::Matrix2d TileJacobian(const PixelRays& rays, int height, const PixelRays::Tile& tile) {
  const int x = (tile.x0 + tile.x1 - 1) / 2, y = (tile.y0 + tile.y1 - 1) / 2;
  const int left = std::max(x - 1, 0), right = std::min(x + 1, rays.width - 1);
  const int up = std::max(y - 1, 0), down = std::min(y + 1, height - 1);
  Eigen::Matrix2d jacobian = Eigen::Matrix2d::Zero();
  if (right > left)
    jacobian.col(0) = (RayAt(rays, right, y) - RayAt(rays, left, y)) / (right - left);
  if (down > up) jacobian.col(1) = (RayAt(rays, x, down) - RayAt(rays, x, up)) / (down - up);
  return jacobian;
}

std::shared_ptr<const PixelRays> ComputePixelRays(const Camera& camera) {
  auto rays = std::make_shared<PixelRays>();
  rays->width = camera.width;
  rays->xy.resize(2 * static_cast<size_t>(camera.width) * camera.height);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector2d normalized = camera.PixelToNormalized(Eigen::Vector2d(x, y));
      float* xy = rays->xy.data() + 2 * (static_cast<size_t>(y) * camera.width + x);
      xy[0] = static_cast<float>(normalized.x());
      xy[1] = static_cast<float>(normalized.y());
    }
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  rays->x_min = rays->y_min = kInf;
  rays->x_max = rays->y_max = -kInf;
  for (int y0 = 0; y0 < camera.height; y0 += kTileSize) {
    for (int x0 = 0; x0 < camera.width; x0 += kTileSize) {
      PixelRays::Tile tile;
      tile.x0 = x0, tile.y0 = y0;
      tile.x1 = std::min(x0 + kTileSize, camera.width);
      tile.y1 = std::min(y0 + kTileSize, camera.height);
      tile.x_min = tile.y_min = kInf;
      tile.x_max = tile.y_max = -kInf;
      for (int y = tile.y0; y < tile.y1; ++y) {
        for (int x = tile.x0; x < tile.x1; ++x) {
          const Eigen::Vector2d ray = RayAt(*rays, x, y);
          tile.x_min = std::min(tile.x_min, ray.x()), tile.x_max = std::max(tile.x_max, ray.x());
          tile.y_min = std::min(tile.y_min, ray.y()), tile.y_max = std::max(tile.y_max, ray.y());
        }
      }
      tile.normalized_from_pixel = TileJacobian(*rays, camera.height, tile);
      rays->x_min = std::min(rays->x_min, tile.x_min),
      rays->x_max = std::max(rays->x_max, tile.x_max);
      rays->y_min = std::min(rays->y_min, tile.y_min),
      rays->y_max = std::max(rays->y_max, tile.y_max);
      rays->tiles.push_back(tile);
    }
  }
  return rays;
}

// The pixel rays cost one Newton solve per pixel for a distorted camera (tens
// of milliseconds per frame), so the last few cameras' rays are kept. Keyed
// by every intrinsic that affects them; thread-safe.
std::shared_ptr<const PixelRays> CachedPixelRays(const Camera& camera) {
  using Key = std::tuple<int, int, double, double, double, double, std::vector<double>>;
  constexpr size_t kCapacity = 8;
  static std::mutex mutex;
  static std::vector<std::pair<Key, std::shared_ptr<const PixelRays>>> cache;  // newest last
  const Key key{camera.width, camera.height, camera.fx,        camera.fy,
                camera.cx,    camera.cy,     camera.distortion};
  const auto find = [&]() -> std::shared_ptr<const PixelRays> {
    const auto it = std::find_if(cache.begin(), cache.end(),
                                 [&](const auto& entry) { return entry.first == key; });
    if (it == cache.end()) return nullptr;
    std::rotate(it, it + 1, cache.end());
    return cache.back().second;
  };
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (auto rays = find()) return rays;
  }
  // Computed outside the lock so that other cameras are not held up.
  auto rays = ComputePixelRays(camera);
  const std::lock_guard<std::mutex> lock(mutex);
  if (auto cached = find()) return cached;
  if (cache.size() == kCapacity) cache.erase(cache.begin());
  cache.emplace_back(key, rays);
  return rays;
}

// A quad made ready for rasterization, in the camera frame.
struct QuadRaster {
  int index = 0;                           // as in RenderedView::surface
  Eigen::Matrix3d abz_from_normalized;     // (x, y, 1) -> (a, b, 1) / z
  double min_z = 0;                        // of the near-clipped quad, for sorting
  double inv_near = 0;                     // 1 / near_m
  std::array<Eigen::Vector2d, 5> polygon;  // near-clipped projection, counter-clockwise
  int polygon_size = 0;
  Eigen::AlignedBox2d box;  // of `polygon`
  const Texture* texture = nullptr;
};

void CheckTexture(const Texture& texture, const std::string& field) {
  const auto fail = [&](const std::string& message) {
    throw InputError(texture.name, 0, field, message);
  };
  if (texture.image.type() != CV_8UC3 || texture.image.empty()) fail("image must be 8UC3");
  if (texture.levels.empty()) fail("mipmaps not built (call BuildMipmaps)");
  if (!texture.alpha.empty()) {
    if (texture.alpha.type() != CV_8UC1 || texture.alpha.size() != texture.image.size()) {
      fail("alpha must be 8UC1 of the image's size");
    }
    if (texture.alpha_levels.size() != texture.levels.size()) {
      fail("alpha mipmaps not built (call BuildMipmaps)");
    }
  }
}

// Sutherland-Hodgman against z >= near: at most one vertex more.
int ClipNear(const std::array<Eigen::Vector3d, 4>& quad, double near,
             std::array<Eigen::Vector3d, 5>* clipped) {
  int count = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& p = quad[i];
    const Eigen::Vector3d& q = quad[(i + 1) % 4];
    if (p.z() >= near) (*clipped)[count++] = p;
    if ((p.z() >= near) != (q.z() >= near)) {
      (*clipped)[count++] = p + (near - p.z()) / (q.z() - p.z()) * (q - p);
    }
  }
  return count;
}

// Whether the quad can be seen at all; fills `raster` when it can.
bool PrepareQuad(const TexturedQuad& quad, const Texture& texture, const Rigid3d& cam_from_world,
                 const RenderOptions& options, QuadRaster* raster) {
  const Eigen::Matrix3d rotation = cam_from_world.rotation.toRotationMatrix();
  const Eigen::Vector3d p0 = cam_from_world * quad.corner;
  const Eigen::Vector3d u = rotation * quad.u_axis, v = rotation * quad.v_axis;
  const std::array<Eigen::Vector3d, 4> corners{p0, p0 + u, p0 + u + v, p0 + v};
  double max_z = -std::numeric_limits<double>::infinity();
  double min_z = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& corner : corners) {
    max_z = std::max(max_z, corner.z()), min_z = std::min(min_z, corner.z());
  }
  // z is affine over the quad, so its range is that of the corners.
  if (max_z < options.near_m || min_z > options.max_distance_m) return false;
  // The camera centre in (or within a nanometre of) the quad's plane sees it
  // edge-on, covering no pixel centre.
  const Eigen::Vector3d normal = u.cross(v);
  if (!(std::abs(normal.dot(p0)) > 1e-9 * normal.norm())) return false;

  std::array<Eigen::Vector3d, 5> clipped;
  raster->polygon_size = ClipNear(corners, options.near_m, &clipped);
  raster->box.setEmpty();
  raster->min_z = std::numeric_limits<double>::infinity();
  for (int i = 0; i < raster->polygon_size; ++i) {
    raster->polygon[i] = clipped[i].head<2>() / clipped[i].z();
    raster->box.extend(raster->polygon[i]);
    raster->min_z = std::min(raster->min_z, clipped[i].z());
  }
  // The projection of a planar convex polygon in front of the camera is
  // convex; orient it counter-clockwise for the tile test.
  double twice_area = 0.0;
  for (int i = 0; i < raster->polygon_size; ++i) {
    const Eigen::Vector2d& a = raster->polygon[i];
    const Eigen::Vector2d& b = raster->polygon[(i + 1) % raster->polygon_size];
    twice_area += a.x() * b.y() - a.y() * b.x();
  }
  if (twice_area < 0.0)
    std::reverse(raster->polygon.begin(), raster->polygon.begin() + raster->polygon_size);

  Eigen::Matrix3d basis;
  basis << u, v, p0;
  raster->abz_from_normalized = basis.inverse();
  raster->inv_near = 1.0 / options.near_m;
  raster->texture = &texture;
  return true;
}

// Whether some pixel centre of the tile may lie inside the quad's projection:
// the bounding boxes overlap and no polygon edge has the whole tile box on its
// outer side (a separating axis). Conservative by a small margin, so that
// rounding cannot drop a pixel the per-pixel test would keep.
bool TileMayCover(const PixelRays::Tile& tile, const QuadRaster& quad) {
  constexpr double kMargin = 1e-9;
  if (tile.x_max < quad.box.min().x() - kMargin || tile.x_min > quad.box.max().x() + kMargin ||
      tile.y_max < quad.box.min().y() - kMargin || tile.y_min > quad.box.max().y() + kMargin) {
    return false;
  }
  for (int i = 0; i < quad.polygon_size; ++i) {
    const Eigen::Vector2d& a = quad.polygon[i];
    const Eigen::Vector2d edge = quad.polygon[(i + 1) % quad.polygon_size] - a;
    // Inside is to the left of a counter-clockwise edge: cross(edge, p - a) >= 0.
    // The tile box corner furthest to the left decides.
    const double x = edge.y() < 0.0 ? tile.x_max : tile.x_min;
    const double y = edge.x() > 0.0 ? tile.y_max : tile.y_min;
    if (edge.x() * (y - a.y()) - edge.y() * (x - a.x()) < -kMargin * edge.norm()) return false;
  }
  return true;
}

// Bilinear interpolation of an 8-bit image with `channels` channels at
// (x, y) (texel centres at integers), edges replicated.
template <int kChannels>
void SampleBilinear(const cv::Mat& image, double x, double y, float* out) {
  const double x_floor = std::floor(x), y_floor = std::floor(y);
  const float fx = static_cast<float>(x - x_floor), fy = static_cast<float>(y - y_floor);
  const int x0 = std::clamp(static_cast<int>(x_floor), 0, image.cols - 1);
  const int x1 = std::clamp(static_cast<int>(x_floor) + 1, 0, image.cols - 1);
  const int y0 = std::clamp(static_cast<int>(y_floor), 0, image.rows - 1);
  const int y1 = std::clamp(static_cast<int>(y_floor) + 1, 0, image.rows - 1);
  const uchar* row0 = image.ptr(y0);
  const uchar* row1 = image.ptr(y1);
  for (int c = 0; c < kChannels; ++c) {
    const float top =
        row0[x0 * kChannels + c] + fx * (row0[x1 * kChannels + c] - row0[x0 * kChannels + c]);
    const float bottom =
        row1[x0 * kChannels + c] + fx * (row1[x1 * kChannels + c] - row1[x0 * kChannels + c]);
    out[c] = top + fy * (bottom - top);
  }
}

// The mipmap level for a pixel, fractional: log2 of texels per pixel rho,
// from the Jacobian d(s, t) / d(pixel); 0 when magnified. Blending the two
// nearest levels (OpenGL's LINEAR_MIPMAP_LINEAR, trilinear filtering) leaves
// no seam where the level changes: a seam would shift the centroid of a
// feature straddling it by about 0.1 px and add edges that are not in the
// scene.
double MipLevel(const QuadRaster& quad, double a, double b, double z,
                const Eigen::Matrix2d& normalized_from_pixel) {
  const Eigen::Matrix3d& h = quad.abz_from_normalized;
  const cv::Mat& image = quad.texture->image;
  Eigen::Matrix2d st_from_normalized;
  st_from_normalized << image.cols * (h(0, 0) - a * h(2, 0)), image.cols * (h(0, 1) - a * h(2, 1)),
      image.rows * (h(1, 0) - b * h(2, 0)), image.rows * (h(1, 1) - b * h(2, 1));
  const Eigen::Matrix2d st_from_pixel = z * st_from_normalized * normalized_from_pixel;
  const double rho2 =
      std::max(st_from_pixel.col(0).squaredNorm(), st_from_pixel.col(1).squaredNorm());
  if (!(rho2 > 1.0)) return 0.0;
  const double last = static_cast<double>(quad.texture->levels.size() - 1);
  return std::min(0.5 * std::log2(rho2), last);
}

// Bilinear sample of level `level` at texture coordinate (a, b) in [0, 1)^2.
// Level-k texel i sits at level-0 coordinate (i + 0.5) 2^k - 0.5, and level-0
// coordinate s = a width - 0.5, so i = a width / 2^k - 0.5.
template <int kChannels>
void SampleLevel(const std::vector<cv::Mat>& levels, const cv::Size& size, int level, double a,
                 double b, float* out) {
  const double scale = std::ldexp(1.0, -level);
  SampleBilinear<kChannels>(levels[level], a * size.width * scale - 0.5,
                            b * size.height * scale - 0.5, out);
}

// Trilinear sample: the two levels around `lambda`, blended.
template <int kChannels>
void SampleTrilinear(const std::vector<cv::Mat>& levels, const cv::Size& size, double lambda,
                     double a, double b, float* out) {
  const int level = static_cast<int>(lambda);
  const auto weight = static_cast<float>(lambda - level);
  SampleLevel<kChannels>(levels, size, level, a, b, out);
  if (weight <= 0.0f || level + 1 >= static_cast<int>(levels.size())) return;
  std::array<float, kChannels> coarse{};
  SampleLevel<kChannels>(levels, size, level + 1, a, b, coarse.data());
  for (int c = 0; c < kChannels; ++c) out[c] += weight * (coarse[c] - out[c]);
}

// Colour of texture coordinate (a, b) in [0, 1)^2, or false where the
// texture is transparent (alpha < 128).
bool Shade(const QuadRaster& quad, double a, double b, double z,
           const Eigen::Matrix2d& normalized_from_pixel, cv::Vec3b* colour) {
  const Texture& texture = *quad.texture;
  const double lambda = MipLevel(quad, a, b, z, normalized_from_pixel);
  const cv::Size size = texture.image.size();
  if (!texture.alpha_levels.empty()) {
    float alpha = 0.0f;
    SampleTrilinear<1>(texture.alpha_levels, size, lambda, a, b, &alpha);
    if (!(alpha >= 127.5f)) return false;  // rounds below 128
  }
  std::array<float, 3> bgr{};
  SampleTrilinear<3>(texture.levels, size, lambda, a, b, bgr.data());
  for (int c = 0; c < 3; ++c) (*colour)[c] = cv::saturate_cast<uchar>(bgr[c]);
  return true;
}

// Draws the quad into the tile's pixels where it is the nearest surface; ties
// in (float) depth go to the lower quad index, so the result does not depend
// on the drawing order.
void RasterizeTile(const QuadRaster& quad, const PixelRays& rays, const PixelRays::Tile& tile,
                   RenderedView* view) {
  const Eigen::Matrix3d& h = quad.abz_from_normalized;
  for (int y = tile.y0; y < tile.y1; ++y) {
    const float* xy = rays.xy.data() + 2 * (static_cast<size_t>(y) * rays.width + tile.x0);
    auto* depth = view->depth.ptr<float>(y);
    auto* surface = view->surface.ptr<int>(y);
    auto* image = view->image.ptr<cv::Vec3b>(y);
    for (int x = tile.x0; x < tile.x1; ++x, xy += 2) {
      const double nx = xy[0], ny = xy[1];
      const double inv_z = h(2, 0) * nx + h(2, 1) * ny + h(2, 2);
      // In front of the near plane (also rejects hits behind the camera).
      if (!(inv_z > 0.0 && inv_z <= quad.inv_near)) continue;
      const double a_over_z = h(0, 0) * nx + h(0, 1) * ny + h(0, 2);
      if (!(a_over_z >= 0.0 && a_over_z < inv_z)) continue;
      const double b_over_z = h(1, 0) * nx + h(1, 1) * ny + h(1, 2);
      if (!(b_over_z >= 0.0 && b_over_z < inv_z)) continue;
      const double z = 1.0 / inv_z;
      const auto z_float = static_cast<float>(z);
      if (z_float > depth[x] || (z_float == depth[x] && quad.index > surface[x])) continue;
      if (!Shade(quad, a_over_z * z, b_over_z * z, z, tile.normalized_from_pixel, &image[x])) {
        continue;
      }
      depth[x] = z_float;
      surface[x] = quad.index;
    }
  }
}

void CheckOptions(const RenderOptions& options) {
  CheckOption(options.near_m > 0.0, "render near_m must be positive");
  CheckOption(options.max_distance_m > options.near_m, "render max_distance_m must exceed near_m");
  CheckOption(options.exposure_gain >= 0.0, "render exposure_gain must not be negative");
  CheckOption(options.gamma > 0.0, "render gamma must be positive");
  CheckOption(options.blur_sigma_px >= 0.0, "render blur_sigma_px must not be negative");
  CheckOption(options.motion_blur_px >= 0.0, "render motion_blur_px must not be negative");
  CheckOption(options.noise_sigma >= 0.0, "render noise_sigma must not be negative");
}

std::vector<QuadRaster> PrepareQuads(const Scene& scene,
                                     const std::vector<TexturedQuad>* extra_quads,
                                     const Rigid3d& cam_from_world, const RenderOptions& options) {
  std::vector<QuadRaster> rasters;
  const size_t count = scene.quads.size() + (extra_quads ? extra_quads->size() : 0);
  for (size_t i = 0; i < count; ++i) {
    const bool extra = i >= scene.quads.size();
    const TexturedQuad& quad = extra ? (*extra_quads)[i - scene.quads.size()] : scene.quads[i];
    const std::string field = std::string(extra ? "extra_quads[" : "quads[") +
                              std::to_string(extra ? i - scene.quads.size() : i) + "].texture";
    if (quad.texture < 0 || quad.texture >= static_cast<int>(scene.textures.size())) {
      throw InputError("scene", 0, field, "no texture " + std::to_string(quad.texture));
    }
    const Texture& texture = scene.textures[quad.texture];
    CheckTexture(texture, field);
    QuadRaster raster;
    raster.index = static_cast<int>(i);
    if (PrepareQuad(quad, texture, cam_from_world, options, &raster)) rasters.push_back(raster);
  }
  // Front to back, so that hidden pixels fail the depth test before shading.
  std::sort(rasters.begin(), rasters.end(), [](const QuadRaster& a, const QuadRaster& b) {
    return a.min_z != b.min_z ? a.min_z < b.min_z : a.index < b.index;
  });
  return rasters;
}

// output = 255 (gain input / 255)^(1 / gamma), through a table.
void ApplyExposure(double gain, double gamma, cv::Mat* image) {
  cv::Mat table(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i) {
    const double linear = std::min(gain * i / 255.0, 1.0);
    table.at<uchar>(i) = cv::saturate_cast<uchar>(255.0 * std::pow(linear, 1.0 / gamma));
  }
  cv::LUT(*image, table, *image);
}

// A horizontal box of `length` pixels centred on each pixel; the end taps
// weigh the fraction of a pixel the box covers, so lengths need not be odd
// integers.
void ApplyMotionBlur(double length, cv::Mat* image) {
  const int radius = static_cast<int>(std::ceil(0.5 * length - 0.5));
  cv::Mat kernel(1, 2 * radius + 1, CV_32F);
  for (int j = -radius; j <= radius; ++j) {
    const double overlap = std::min(j + 0.5, 0.5 * length) - std::max(j - 0.5, -0.5 * length);
    kernel.at<float>(j + radius) = static_cast<float>(std::max(overlap, 0.0) / length);
  }
  cv::filter2D(*image, *image, -1, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
}

// Gaussian noise from cv::RNG, whose state is the seed mixed by SplitMix64
// (Steele et al. 2014): cv::RNG's multiply-with-carry gives correlated
// streams for neighbouring small seeds.
void ApplyNoise(double sigma, uint64_t seed, cv::Mat* image) {
  cv::RNG rng(SplitMix64(seed));
  cv::Mat noise(image->size(), CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat noisy;
  image->convertTo(noisy, CV_32FC3);
  noisy += noise;
  noisy.convertTo(*image, CV_8UC3);  // rounds and saturates
}

void ApplyPhotometry(const RenderOptions& options, cv::Mat* image) {
  if (options.exposure_gain != 1.0 || options.gamma != 1.0) {
    ApplyExposure(options.exposure_gain, options.gamma, image);
  }
  if (options.blur_sigma_px > 0.0) {
    cv::GaussianBlur(*image, *image, cv::Size(0, 0), options.blur_sigma_px, options.blur_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  if (options.motion_blur_px > 1.0) ApplyMotionBlur(options.motion_blur_px, image);
  if (options.noise_sigma > 0.0) ApplyNoise(options.noise_sigma, options.noise_seed, image);
}

}  // namespace

RenderedView Render(const Scene& scene, const Camera& camera, const Rigid3d& cam_from_world,
                    const RenderOptions& options, const std::vector<TexturedQuad>* extra_quads) {
  camera.Check("render camera");
  CheckOptions(options);
  const std::shared_ptr<const PixelRays> rays = CachedPixelRays(camera);
  RenderedView view;
  view.image = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(scene.sky_bgr));
  view.surface = cv::Mat(camera.height, camera.width, CV_32SC1, cv::Scalar(-1));
  view.depth = cv::Mat(camera.height, camera.width, CV_32FC1,
                       cv::Scalar(std::numeric_limits<float>::infinity()));
  for (const QuadRaster& quad : PrepareQuads(scene, extra_quads, cam_from_world, options)) {
    if (quad.box.max().x() < rays->x_min || quad.box.min().x() > rays->x_max ||
        quad.box.max().y() < rays->y_min || quad.box.min().y() > rays->y_max) {
      continue;
    }
    for (const PixelRays::Tile& tile : rays->tiles) {
      if (TileMayCover(tile, quad)) RasterizeTile(quad, *rays, tile, &view);
    }
  }
  ApplyPhotometry(options, &view.image);
  return view;
}

}  // namespace bimodal
