#include "tools/sim/textures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace bimodal {
namespace {

// Photographs of opencv-doc's examples/data with buildings, texture or
// poster-like content (a poster or mural on a facade is as real as a wall).
constexpr std::array<const char*, 16> kPhotoNames = {
    "building.jpg", "leuvenA.jpg",   "leuvenB.jpg",      "graf1.png",  "graf3.png",  "home.jpg",
    "aero1.jpg",    "aero3.jpg",     "box_in_scene.png", "fruits.jpg", "messi5.jpg", "board.jpg",
    "baboon.jpg",   "butterfly.jpg", "starry_night.jpg", "stuff.jpg"};

constexpr std::array<const char*, 12> kShopWords = {"CAFE",   "BAKERY", "PHARMACY", "BOOKS",
                                                    "HOTEL",  "BANK",   "FLOWERS",  "PIZZA",
                                                    "MARKET", "SHOES",  "OPTICS",   "DELI"};

cv::RNG MakeRng(Random& random) { return cv::RNG(random.NextU64()); }

cv::Scalar RandomColour(Random& random, double low, double high) {
  return {random.Uniform(low, high), random.Uniform(low, high), random.Uniform(low, high)};
}

// Multi-scale noise: a cheap stand-in for plaster, asphalt or foliage.
cv::Mat FractalNoise(int width, int height, double amplitude, Random& random) {
  cv::RNG rng = MakeRng(random);
  cv::Mat sum(height, width, CV_32F, cv::Scalar(0));
  for (int octave = 0; octave < 4; ++octave) {
    const int step = 1 << (octave * 2);
    cv::Mat coarse(std::max(2, height / step), std::max(2, width / step), CV_32F);
    rng.fill(coarse, cv::RNG::NORMAL, 0.0, amplitude / (octave + 1));
    cv::Mat up;
    cv::resize(coarse, up, sum.size(), 0, 0, cv::INTER_LINEAR);
    sum += up;
  }
  return sum;
}

cv::Mat ToBgr(const cv::Mat& grey_noise, const cv::Scalar& base) {
  std::array<cv::Mat, 3> channels;
  for (int c = 0; c < 3; ++c) {
    cv::Mat channel = grey_noise + base[c];
    channel.convertTo(channels[c], CV_8U);
  }
  cv::Mat bgr;
  cv::merge(channels.data(), 3, bgr);
  return bgr;
}

cv::Mat PhotoBase(const PhotoLibrary& library, int width, int height, Random& random) {
  const cv::Mat& photo =
      library.photos[static_cast<size_t>(random.UniformInt(0, library.photos.size() - 1))];
  // The largest crop with the facade's aspect, scaled down at random.
  const double aspect = static_cast<double>(width) / height;
  double crop_w = photo.cols;
  double crop_h = crop_w / aspect;
  if (crop_h > photo.rows) {
    crop_h = photo.rows;
    crop_w = crop_h * aspect;
  }
  const double shrink = random.Uniform(0.45, 1.0);
  const int cw = std::max(8, static_cast<int>(crop_w * shrink));
  const int ch = std::max(8, static_cast<int>(crop_h * shrink));
  const int x = static_cast<int>(random.Uniform(0, photo.cols - cw + 1));
  const int y = static_cast<int>(random.Uniform(0, photo.rows - ch + 1));
  cv::Mat base;
  cv::resize(photo(cv::Rect(x, y, cw, ch)), base, {width, height}, 0, 0, cv::INTER_CUBIC);
  if (random.Uniform() < 0.5) cv::flip(base, base, 1);
  // Colour and contrast change, so crops of one photo differ.
  const cv::Scalar gain = RandomColour(random, 0.7, 1.2);
  const double offset = random.Uniform(-25, 25);
  std::array<cv::Mat, 3> channels;
  cv::split(base, channels.data());
  for (int c = 0; c < 3; ++c) channels[c].convertTo(channels[c], CV_8U, gain[c], offset);
  cv::merge(channels.data(), 3, base);
  return base;
}

cv::Mat ProceduralBase(int width, int height, double texel_size_m, Random& random) {
  const cv::Scalar colour = RandomColour(random, 70, 200);
  cv::Mat base = ToBgr(FractalNoise(width, height, 12.0, random), colour);
  if (random.Uniform() < 0.5) {  // brick courses
    const int course = std::max(2, static_cast<int>(0.075 / texel_size_m));
    const int brick = course * 3;
    const cv::Scalar mortar = colour * 0.6;
    for (int row = 0, y = 0; y < height; ++row, y += course) {
      cv::line(base, {0, y}, {width - 1, y}, mortar, 1);
      for (int x = (row % 2) * brick / 2; x < width; x += brick) {
        cv::line(base, {x, y}, {x, std::min(height - 1, y + course)}, mortar, 1);
      }
    }
  }
  return base;
}

void DrawWindow(cv::Mat& image, const cv::Rect& rect, int frame_px, Random& random) {
  const cv::Scalar frame = RandomColour(random, 170, 250);
  cv::rectangle(image, rect, frame, cv::FILLED);
  const cv::Rect glass(rect.x + frame_px, rect.y + frame_px, rect.width - 2 * frame_px,
                       rect.height - 2 * frame_px);
  if (glass.width <= 2 || glass.height <= 2) return;
  const cv::Scalar dark = RandomColour(random, 20, 90);
  cv::rectangle(image, glass, dark, cv::FILLED);
  // A reflection: a lighter diagonal band, different in every window.
  const int offset = static_cast<int>(random.Uniform(0, glass.width));
  const std::array<cv::Point, 4> band = {
      cv::Point(glass.x + offset, glass.y), cv::Point(glass.x + offset + glass.width / 4, glass.y),
      cv::Point(glass.x + offset - glass.width / 4, glass.y + glass.height - 1),
      cv::Point(glass.x + offset - glass.width / 2, glass.y + glass.height - 1)};
  cv::Mat roi = image(glass);
  std::array<cv::Point, 4> shifted;
  for (size_t i = 0; i < band.size(); ++i) shifted[i] = band[i] - glass.tl();
  cv::fillConvexPoly(roi, shifted.data(), 4, dark + cv::Scalar(40, 40, 40));
  if (random.Uniform() < 0.6) {  // mullion
    cv::line(image, {glass.x + glass.width / 2, glass.y},
             {glass.x + glass.width / 2, glass.y + glass.height}, frame, std::max(1, frame_px / 2));
  }
}

void DrawText(cv::Mat& image, const std::string& text, const cv::Rect& box,
              const cv::Scalar& colour) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_DUPLEX, 1.0, 2, &baseline);
  const double scale =
      std::min(0.9 * box.width / size.width, 0.7 * box.height / (size.height + baseline));
  if (scale <= 0.05) return;
  const int thickness = std::max(1, static_cast<int>(2 * scale));
  const cv::Point origin(box.x + static_cast<int>(0.05 * box.width),
                         box.y + static_cast<int>(0.5 * box.height + 0.5 * size.height * scale));
  cv::putText(image, text, origin, cv::FONT_HERSHEY_DUPLEX, scale, colour, thickness, cv::LINE_AA);
}

void DrawShopFront(cv::Mat& image, int px_per_m, Random& random) {
  const int width = image.cols;
  const int height = image.rows;
  const int sign_top = height - static_cast<int>(3.6 * px_per_m);
  const cv::Rect sign(static_cast<int>(0.08 * width), sign_top, static_cast<int>(0.84 * width),
                      static_cast<int>(0.6 * px_per_m));
  const cv::Scalar board = RandomColour(random, 20, 230);
  cv::rectangle(image, sign, board, cv::FILLED);
  const std::string word =
      kShopWords[static_cast<size_t>(random.UniformInt(0, kShopWords.size() - 1))];
  const cv::Scalar ink =
      board[0] + board[1] + board[2] > 380 ? cv::Scalar(20, 20, 20) : cv::Scalar(240, 240, 240);
  DrawText(image, word + " " + std::to_string(random.UniformInt(1, 99)), sign, ink);
  const cv::Rect shop(sign.x, sign_top + sign.height + px_per_m / 5, sign.width,
                      height - sign_top - sign.height - px_per_m / 5);
  DrawWindow(image, shop, std::max(2, px_per_m / 12), random);
}

}  // namespace

PhotoLibrary LoadPhotoLibrary(const std::string& folder) {
  PhotoLibrary library;
  if (folder.empty()) return library;
  for (const char* name : kPhotoNames) {
    const std::string path = folder + "/" + name;
    if (!std::filesystem::is_regular_file(path)) continue;  // spares OpenCV's warning
    cv::Mat photo = cv::imread(path, cv::IMREAD_COLOR);
    if (photo.empty() || photo.cols < 64 || photo.rows < 64) continue;
    library.photos.push_back(photo);
    library.names.emplace_back(name);
  }
  return library;
}

Texture MakeFacadeTexture(const PhotoLibrary& library, int width_px, int height_px,
                          double texel_size_m, bool with_shop, Random& random) {
  Texture texture;
  texture.name = library.photos.empty() ? "procedural-facade" : "photo-facade";
  cv::Mat image = library.photos.empty() ? ProceduralBase(width_px, height_px, texel_size_m, random)
                                         : PhotoBase(library, width_px, height_px, random);
  const int px_per_m = std::max(1, static_cast<int>(std::lround(1.0 / texel_size_m)));
  // Windows on a grid of floors (3 m) and bays, some left out.
  const double bay_m = random.Uniform(2.4, 4.0);
  const double window_w_m = random.Uniform(0.8, std::min(1.8, bay_m - 0.5));
  const double window_h_m = random.Uniform(1.1, 1.8);
  const int bays = std::max(1, static_cast<int>(width_px / (bay_m * px_per_m)));
  const double margin = (width_px - bays * bay_m * px_per_m) / 2.0;
  const int ground_floors = with_shop ? 1 : 0;
  const double fill = random.Uniform(0.55, 0.95);
  for (int floor = ground_floors;; ++floor) {
    const int bottom = height_px - static_cast<int>((floor * 3.0 + 0.9) * px_per_m);
    const int top = bottom - static_cast<int>(window_h_m * px_per_m);
    if (top < px_per_m / 2) break;
    for (int bay = 0; bay < bays; ++bay) {
      if (random.Uniform() > fill) continue;
      const int left =
          static_cast<int>(margin + (bay + 0.5) * bay_m * px_per_m - 0.5 * window_w_m * px_per_m);
      DrawWindow(image, {left, top, static_cast<int>(window_w_m * px_per_m), bottom - top},
                 std::max(2, px_per_m / 14), random);
    }
  }
  if (with_shop && height_px > 4 * px_per_m) DrawShopFront(image, px_per_m, random);
  // A house number beside the door, where one is.
  if (height_px > 3 * px_per_m && width_px > 2 * px_per_m) {
    const cv::Rect plate(static_cast<int>(random.Uniform(0.05, 0.8) * width_px),
                         height_px - static_cast<int>(2.6 * px_per_m), px_per_m / 2, px_per_m / 3);
    cv::rectangle(image, plate, cv::Scalar(230, 230, 230), cv::FILLED);
    DrawText(image, std::to_string(random.UniformInt(1, 250)), plate, cv::Scalar(30, 30, 30));
  }
  texture.image = image;
  BuildMipmaps(texture);
  return texture;
}

Texture MakeGroundTexture(int width_px, int height_px, Random& random) {
  Texture texture;
  texture.name = "asphalt";
  texture.image = ToBgr(FractalNoise(width_px, height_px, 6.0, random),
                        cv::Scalar::all(random.Uniform(70, 95)));
  const int y = height_px / 2;
  const int dash = width_px / 6;
  for (int x = dash / 2; x < width_px; x += 2 * dash) {
    cv::rectangle(texture.image, {x, y - height_px / 80}, {x + dash, y + height_px / 80},
                  cv::Scalar(215, 215, 215), cv::FILLED);
  }
  BuildMipmaps(texture);
  return texture;
}

cv::Scalar RandomCarColour(Random& random) {
  static constexpr std::array<std::array<double, 3>, 8> kColours = {{{40, 40, 40},
                                                                     {220, 220, 220},
                                                                     {160, 160, 170},
                                                                     {40, 40, 170},
                                                                     {150, 70, 30},
                                                                     {60, 120, 60},
                                                                     {30, 160, 220},
                                                                     {110, 50, 90}}};
  const auto& c = kColours[static_cast<size_t>(random.UniformInt(0, kColours.size() - 1))];
  return {c[0], c[1], c[2]};
}

Texture MakeCarTexture(CarFace face, const cv::Scalar& body_bgr, Random& random) {
  Texture texture;
  const cv::Size size = face == CarFace::kSide  ? cv::Size(352, 120)
                        : face == CarFace::kEnd ? cv::Size(144, 120)
                                                : cv::Size(352, 144);
  texture.name = "car";
  texture.image = ToBgr(FractalNoise(size.width, size.height, 4.0, random), body_bgr);
  cv::Mat& image = texture.image;
  if (face == CarFace::kSide) {
    DrawWindow(image, {60, 8, 110, 42}, 3, random);
    DrawWindow(image, {180, 8, 110, 42}, 3, random);
    for (const int x : {70, 282}) {
      cv::circle(image, {x, 100}, 22, cv::Scalar(25, 25, 25), cv::FILLED);
      cv::circle(image, {x, 100}, 10, cv::Scalar(150, 150, 150), cv::FILLED);
    }
  } else if (face == CarFace::kEnd) {
    DrawWindow(image, {14, 8, 116, 40}, 3, random);
    cv::rectangle(image, {10, 62}, {34, 76}, cv::Scalar(30, 30, 200), cv::FILLED);
    cv::rectangle(image, {110, 62}, {134, 76}, cv::Scalar(30, 30, 200), cv::FILLED);
    cv::rectangle(image, {48, 80}, {96, 94}, cv::Scalar(235, 235, 235), cv::FILLED);
    DrawText(image, std::to_string(random.UniformInt(100, 999)), {48, 80, 48, 14},
             cv::Scalar(20, 20, 20));
  }
  BuildMipmaps(texture);
  return texture;
}

Texture MakePoleTexture(Random& random) {
  Texture texture;
  texture.name = "pole";
  texture.image = ToBgr(FractalNoise(16, 400, 5.0, random), RandomColour(random, 70, 120));
  cv::rectangle(texture.image, {0, 60}, {15, 100}, RandomColour(random, 30, 240), cv::FILLED);
  BuildMipmaps(texture);
  return texture;
}

Texture MakeTreeTexture(Random& random) {
  Texture texture;
  texture.name = "tree";
  const int width = 256;
  const int height = 384;
  cv::Mat noise = FractalNoise(width, height, 30.0, random);
  texture.image = ToBgr(noise, cv::Scalar(40, 110, 60));
  texture.alpha = cv::Mat(height, width, CV_8U, cv::Scalar(0));
  cv::rectangle(texture.image, {118, 200}, {138, height - 1}, cv::Scalar(30, 50, 70), cv::FILLED);
  cv::rectangle(texture.alpha, {118, 200}, {138, height - 1}, cv::Scalar(255), cv::FILLED);
  // Foliage: overlapping discs with ragged edges (the noise thresholds them).
  for (int i = 0; i < 9; ++i) {
    const cv::Point centre(static_cast<int>(random.Uniform(70, 186)),
                           static_cast<int>(random.Uniform(60, 190)));
    cv::circle(texture.alpha, centre, static_cast<int>(random.Uniform(40, 70)), cv::Scalar(255),
               cv::FILLED);
  }
  cv::Mat holes = noise > 25.0;
  texture.alpha.setTo(0, holes);
  BuildMipmaps(texture);
  return texture;
}

Texture MakePersonTexture(Random& random) {
  Texture texture;
  texture.name = "person";
  const int width = 96;
  const int height = 256;
  texture.image = cv::Mat(height, width, CV_8UC3, RandomColour(random, 20, 230));
  texture.alpha = cv::Mat(height, width, CV_8U, cv::Scalar(0));
  const cv::Scalar skin(random.Uniform(60, 160), random.Uniform(90, 180), random.Uniform(130, 220));
  const cv::Scalar trousers = RandomColour(random, 20, 120);
  cv::circle(texture.image, {48, 20}, 16, skin, cv::FILLED);
  cv::circle(texture.alpha, {48, 20}, 16, cv::Scalar(255), cv::FILLED);
  cv::ellipse(texture.alpha, {48, 90}, {34, 58}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::rectangle(texture.image, {18, 140}, {78, height - 1}, trousers, cv::FILLED);
  cv::rectangle(texture.alpha, {22, 140}, {46, height - 1}, cv::Scalar(255), cv::FILLED);
  cv::rectangle(texture.alpha, {50, 140}, {74, height - 1}, cv::Scalar(255), cv::FILLED);
  // Some print on the shirt, so that occluders carry features of their own
  // (wrong matches the localizer must survive).
  DrawText(texture.image, std::to_string(random.UniformInt(1, 99)), {30, 70, 36, 30},
           RandomColour(random, 0, 255));
  BuildMipmaps(texture);
  return texture;
}

}  // namespace bimodal
