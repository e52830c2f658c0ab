#include "mapper/front_end.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mapper/frame_geotags.h"
#include "mapper/frames.h"
#include "shared/camera/exif.h"
#include "shared/camera/intrinsics_io.h"
#include "shared/geodesy/geodesy.h"
#include "shared/util/error.h"
#include "shared/util/log.h"
#include "shared/util/progress.h"
#include "shared/util/timer.h"

namespace bimodal {
namespace {

struct FrameFeatures {
  Features features;
  std::vector<uint8_t> signature;
};

// The frames' features, read from the source as the key-frame rule asks for
// them and released once it cannot ask again: what is held is the key
// frames and the frames from the last key frame to the furthest one looked
// at (see front_end.h), not the whole video.
class FrameWindow {
 public:
  // `read(&frame)` reads the next frame's features; false at the end.
  explicit FrameWindow(std::function<bool(FrameFeatures*)> read) : read_(std::move(read)) {}

  // Whether frame `index` exists, reading up to it.
  bool Has(int index) {
    while (!ended_ && read_count_ <= index) {
      FrameFeatures frame;
      if (!read_(&frame)) {
        ended_ = true;
        break;
      }
      held_.emplace(read_count_++, std::move(frame));
      max_held_ = std::max(max_held_, held_.size());
    }
    return index < read_count_;
  }
  const FrameFeatures& At(int index) const {
    CheckHeld(index);
    return held_.at(index);
  }
  FrameFeatures Take(int index) {
    CheckHeld(index);
    FrameFeatures frame = std::move(held_.at(index));
    held_.erase(index);
    return frame;
  }
  // Releases the frames before `index` that are not key frames.
  void ReleaseBefore(int index, const std::set<int>& keep) {
    for (auto it = held_.begin(); it != held_.end() && it->first < index;) {
      it = keep.count(it->first) != 0 ? std::next(it) : held_.erase(it);
    }
  }
  int read_count() const { return read_count_; }
  int max_held() const { return static_cast<int>(max_held_); }

 private:
  std::function<bool(FrameFeatures*)> read_;
  // A frame asked for after its release (or before it was read) is a bug in
  // the window's bookkeeping, never a silent change of the output.
  void CheckHeld(int index) const {
    if (held_.count(index) == 0) {
      throw std::logic_error("frame " + std::to_string(index) + " released");
    }
  }

  std::map<int, FrameFeatures> held_;
  int read_count_ = 0;
  bool ended_ = false;
  size_t max_held_ = 0;
};

class PairMatcher {
 public:
  PairMatcher(const FrameWindow& frames, const Camera* camera, const FrontEndOptions& options)
      : frames_(frames), camera_(camera), options_(options) {}

  const VerifiedMatches& Verified(int a, int b) {
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    auto it = cache_.find(key);
    if (it == cache_.end()) {
      const Features& first = frames_.At(key.first).features;
      const Features& second = frames_.At(key.second).features;
      const std::vector<FeatureMatch> matches =
          MatchDescriptors(first.descriptors, second.descriptors, options_.matching);
      it = cache_
               .emplace(key,
                        VerifyMatches(first, second, matches, camera_, camera_, options_.verify))
               .first;
    }
    return it->second;
  }
  int Shared(int a, int b) {
    const VerifiedMatches& verified = Verified(a, b);
    return verified.linked() ? static_cast<int>(verified.inliers.size()) : 0;
  }
  // Forgets the pairs the key-frame rule will not ask for again, now that
  // `last` is the last key frame: it pairs later frames only with key
  // frames, so what is kept is a key frame with a frame after `last`, and
  // two key frames (for the matching that follows).
  void Release(int last, const std::set<int>& keys) {
    for (auto it = cache_.begin(); it != cache_.end();) {
      const auto [a, b] = it->first;
      const bool needed = keys.count(a) != 0 && (b > last || keys.count(b) != 0);
      it = needed ? std::next(it) : cache_.erase(it);
    }
  }

 private:
  const FrameWindow& frames_;
  const Camera* camera_;
  const FrontEndOptions& options_;
  std::map<std::pair<int, int>, VerifiedMatches> cache_;
};

// The intrinsics file's camera; else the first image's EXIF; else the
// field-of-view default.
Camera ChooseCamera(const std::optional<Camera>& file_camera, const Frame& first) {
  if (file_camera) return *file_camera;
  if (!first.path.empty()) {
    if (std::optional<Camera> camera = CameraFromExif(ReadExif(first.path))) return *camera;
  }
  LogWarning() << "no intrinsics file and no EXIF focal length: a 60-degree field of view is "
                  "assumed; verification is uncalibrated";
  return DefaultCamera(first.image.cols, first.image.rows);
}

std::optional<Geotag> ExifGeotag(const std::string& path) {
  const ExifInfo exif = ReadExif(path);
  if (!exif.gps_lat_deg || !exif.gps_lon_deg) return std::nullopt;
  return Geotag{{*exif.gps_lat_deg, *exif.gps_lon_deg, exif.gps_alt_m.value_or(0.0)}, 0.0, false};
}

// A geotag's accuracy when it states none (EXIF GPS): geo-registration's
// default_accuracy_m.
constexpr double kUnknownGeotagAccuracyM = 10.0;

// Whether key frames a and b may be a loop candidate: always, unless both
// have geotags farther apart (horizontally) than `radius_m` plus three
// times their combined accuracy.
std::function<bool(int, int)> LoopReach(const FrontEndResult& result, double radius_m) {
  struct Place {
    Eigen::Vector2d east_north;
    double accuracy_m;
  };
  std::vector<std::optional<Place>> places;
  std::optional<EnuFrame> enu;
  for (const KeyFrameChoice& key : result.key_frames) {
    const std::optional<Geotag>& tag = result.geotags[static_cast<size_t>(key.frame)];
    if (radius_m <= 0 || !tag) {
      places.emplace_back();
      continue;
    }
    if (!enu) enu.emplace(tag->position);
    places.emplace_back(Place{enu->ToEnu(tag->position).head<2>(),
                              tag->accuracy_m > 0 ? tag->accuracy_m : kUnknownGeotagAccuracyM});
  }
  return [places = std::move(places), radius_m](int a, int b) {
    const auto& pa = places[static_cast<size_t>(a)];
    const auto& pb = places[static_cast<size_t>(b)];
    if (!pa || !pb) return true;
    const double reach = radius_m + 3.0 * std::hypot(pa->accuracy_m, pb->accuracy_m);
    return (pa->east_north - pb->east_north).norm() <= reach;
  };
}

}  // namespace

void FrontEndOptions::Check() const {
  features.Check();
  signature.Check();
  matching.Check();
  verify.Check();
  key_frames.Check();
  CheckOption(sequential_neighbours >= 1, "sequential_neighbours must be >= 1");
  CheckOption(max_image_pixels > 0, "max_image_pixels (--max-image-pixels) must be positive");
  CheckOption(loop_candidates >= 0, "loop_candidates must be >= 0");
  CheckOption(std::isfinite(loop_radius_m) && loop_radius_m >= 0,
              "loop_radius_m (--loop-radius) must be >= 0 (0: no geotag gate)");
}

FrontEndResult RunFrontEnd(const FrontEndOptions& options) {
  options.Check();
  FrontEndResult result;
  result.input = options.input;
  result.max_image_pixels = options.max_image_pixels;
  std::optional<Camera> file_camera;
  if (!options.intrinsics_path.empty()) file_camera = ReadIntrinsics(options.intrinsics_path);
  std::optional<GeotagTable> geotag_table;
  if (!options.geotags_path.empty()) geotag_table = ReadGeotagsFile(options.geotags_path);
  FrameSource source(options.input, options.max_image_pixels);
  std::vector<FrameStamp> stamps;
  std::vector<std::optional<Geotag>> exif_geotags;

  const Timer timer;
  double seconds_reading = 0;
  const int cells = options.features.grid_rows * options.features.grid_cols;
  Progress progress("frames read", static_cast<size_t>(std::max(0, source.ExpectedFrames())));
  FrameWindow frames([&](FrameFeatures* f) {
    const Timer read_timer;
    Frame frame;
    if (!source.Next(&frame)) return false;
    if (frame.index == 0) result.camera = ChooseCamera(file_camera, frame);
    const Camera& camera = result.camera;
    if (frame.image.cols != camera.width || frame.image.rows != camera.height) {
      throw InputError(file_camera ? options.intrinsics_path : frame.name, 0, "image_width",
                       "intrinsics are for " + std::to_string(camera.width) + "x" +
                           std::to_string(camera.height) + ", but " + frame.name + " is " +
                           std::to_string(frame.image.cols) + "x" +
                           std::to_string(frame.image.rows));
    }
    f->features = ExtractGridSift(frame.image, options.features);
    f->signature = ComputeSignature(f->features, cells, options.signature);
    result.frame_names.push_back(frame.name);
    stamps.push_back({frame.index, frame.name, frame.time_s, source.is_video()});
    if (!geotag_table && !frame.path.empty()) exif_geotags.push_back(ExifGeotag(frame.path));
    result.features_per_frame.push_back(static_cast<int>(f->features.keypoints.size()));
    progress.Advance();
    seconds_reading += read_timer.ElapsedSeconds();
    return true;
  });
  frames.Has(0);  // the first frame decides the camera, and whether it is calibrated
  result.calibrated = result.camera.source != IntrinsicsSource::kDefault;

  // Key frames as the frames arrive; once one is chosen, the frames before
  // it (but the key frames) and their pairs are not asked for again.
  PairMatcher matcher(frames, result.calibrated ? &result.camera : nullptr, options);
  std::set<int> key_set;
  result.key_frames = SelectKeyFrames(
      [&](int frame) { return frames.Has(frame); },
      [&](int a, int b) { return matcher.Shared(a, b); }, options.key_frames,
      [&](const KeyFrameChoice& key) {
        key_set.insert(key.frame);
        frames.ReleaseBefore(key.frame, key_set);
        matcher.Release(key.frame, key_set);
        LogInfo() << "key frame " << key.frame << " ("
                  << result.frame_names[static_cast<size_t>(key.frame)] << "): " << key.reason;
      });
  progress.Finish();
  const int n = frames.read_count();
  frames.ReleaseBefore(n, key_set);
  matcher.Release(n, key_set);
  result.max_frames_held = frames.max_held();
  result.seconds_features = seconds_reading;
  result.seconds_key_frames = timer.ElapsedSeconds() - seconds_reading;
  LogInfo() << n << " frames read, features in " << result.seconds_features << " s, camera from "
            << IntrinsicsSourceName(result.camera.source) << "; at most " << result.max_frames_held
            << " frames' features held";
  if (geotag_table) {
    result.geotags = GeotagFrames(*geotag_table, stamps);
    result.geotag_source = options.geotags_path;
  } else if (std::any_of(exif_geotags.begin(), exif_geotags.end(),
                         [](const auto& tag) { return tag.has_value(); })) {
    result.geotags = exif_geotags;
    result.geotag_source = "exif";
  } else {
    result.geotags.assign(static_cast<size_t>(n), std::nullopt);
  }

  result.key_of_frame.assign(static_cast<size_t>(n), 0);
  for (size_t k = 0; k < result.key_frames.size(); ++k) {
    const int from = result.key_frames[k].frame;
    const int to = k + 1 < result.key_frames.size() ? result.key_frames[k + 1].frame : n;
    for (int f = from; f < to; ++f)
      result.key_of_frame[static_cast<size_t>(f)] = static_cast<int>(k);
  }

  // Pairs of key frames: sequential neighbours, then each key frame's
  // nearest others by signature (loop candidates) among those the geotags
  // leave within reach, each pair once.
  const Timer match_timer;
  const int keys = static_cast<int>(result.key_frames.size());
  const auto frame_of = [&](int k) { return result.key_frames[static_cast<size_t>(k)].frame; };
  // Up to rotation: a collection may hold views taken upside down or on
  // their side (templering's frames 32-39 and 42-47, against their
  // neighbours round the ring), whose cells the upright layout does not
  // line up.
  const auto signature_distance = [&](int a, int b) {
    return SignatureDistanceUpToRotation(frames.At(frame_of(a)).signature,
                                         frames.At(frame_of(b)).signature,
                                         options.features.grid_rows, options.features.grid_cols);
  };
  const std::function<bool(int, int)> within_reach = LoopReach(result, options.loop_radius_m);
  result.loop_radius_m = options.loop_radius_m;
  std::set<std::pair<int, int>> done;
  const auto add_pair = [&](int a, int b, const std::string& kind) {
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    if (!done.insert(key).second) return;
    KeyFramePair pair;
    pair.key1 = key.first;
    pair.key2 = key.second;
    pair.kind = kind;
    pair.signature_distance = signature_distance(key.first, key.second);
    const VerifiedMatches& verified = matcher.Verified(frame_of(key.first), frame_of(key.second));
    pair.matches = verified.candidates;
    pair.inliers = static_cast<int>(verified.inliers.size());
    pair.model = verified.model;
    pair.reason = verified.reason;
    if (verified.linked()) pair.inlier_matches = verified.inliers;
    result.pairs.push_back(pair);
  };
  Progress pair_progress("key-frame pairs", static_cast<size_t>(keys));
  for (int a = 0; a < keys; ++a) {
    for (int b = a + 1; b <= std::min(keys - 1, a + options.sequential_neighbours); ++b) {
      add_pair(a, b, "sequential");
    }
    std::vector<std::pair<int, int>> ranked;  // (distance, key)
    for (int b = 0; b < keys; ++b) {
      if (std::abs(b - a) <= options.sequential_neighbours) continue;
      if (!within_reach(a, b)) {
        if (b > a) ++result.loop_pairs_beyond_radius;
        continue;
      }
      ranked.emplace_back(signature_distance(a, b), b);
    }
    std::sort(ranked.begin(), ranked.end());
    for (size_t r = 0; r < ranked.size() && r < static_cast<size_t>(options.loop_candidates); ++r) {
      add_pair(a, ranked[r].second, "loop");
    }
    pair_progress.Advance();
  }
  std::sort(result.pairs.begin(), result.pairs.end(), [](const auto& x, const auto& y) {
    return std::make_pair(x.key1, x.key2) < std::make_pair(y.key1, y.key2);
  });
  result.seconds_matching = match_timer.ElapsedSeconds();
  for (const KeyFrameChoice& key : result.key_frames) {
    FrameFeatures frame = frames.Take(key.frame);
    result.key_features.push_back(std::move(frame.features));
    result.key_signatures.push_back(std::move(frame.signature));
  }
  LogInfo() << result.key_frames.size() << " key frames of " << n << " in "
            << result.seconds_key_frames << " s; " << result.pairs.size() << " key-frame pairs in "
            << result.seconds_matching << " s";
  return result;
}

std::string FrontEndToJson(const FrontEndResult& result) {
  using nlohmann::json;
  json out;
  out["input"] = result.input;
  out["calibrated"] = result.calibrated;
  const Camera& camera = result.camera;
  out["camera"] = {{"source", IntrinsicsSourceName(camera.source)},
                   {"width", camera.width},
                   {"height", camera.height},
                   {"fx", camera.fx},
                   {"fy", camera.fy},
                   {"cx", camera.cx},
                   {"cy", camera.cy},
                   {"distortion", camera.distortion}};
  out["geotags"] = result.geotag_source;
  out["geotagged_frames"] = std::count_if(result.geotags.begin(), result.geotags.end(),
                                          [](const auto& tag) { return tag.has_value(); });
  out["frames"] = result.frame_names.size();
  json key_frames = json::array();
  for (const KeyFrameChoice& key : result.key_frames) {
    json k;
    k["frame"] = key.frame;
    k["name"] = result.frame_names[static_cast<size_t>(key.frame)];
    k["features"] = result.features_per_frame[static_cast<size_t>(key.frame)];
    if (key.shared_last >= 0) k["shared_with_last"] = key.shared_last;
    if (key.shared_before >= 0) k["shared_with_before"] = key.shared_before;
    k["new_segment"] = key.new_segment;
    if (const auto& tag = result.geotags[static_cast<size_t>(key.frame)]) {
      k["geotag"] = {{"lat", tag->position.lat_deg},
                     {"lon", tag->position.lon_deg},
                     {"alt", tag->position.alt_m},
                     {"accuracy_m", tag->accuracy_m},
                     {"interpolated", tag->interpolated}};
    }
    k["reason"] = key.reason;
    key_frames.push_back(k);
  }
  out["key_frames"] = key_frames;
  out["key_of_frame"] = result.key_of_frame;
  out["max_frames_held"] = result.max_frames_held;
  json pairs = json::array();
  int linked = 0;
  for (const KeyFramePair& pair : result.pairs) {
    json p;
    p["key1"] = pair.key1;
    p["key2"] = pair.key2;
    p["kind"] = pair.kind;
    p["signature_distance"] = pair.signature_distance;
    p["matches"] = pair.matches;
    p["inliers"] = pair.inliers;
    p["model"] = pair.model;
    p["linked"] = pair.reason.empty();
    if (!pair.reason.empty()) p["reason"] = pair.reason;
    linked += pair.reason.empty() ? 1 : 0;
    pairs.push_back(p);
  }
  out["pairs"] = pairs;
  out["linked_pairs"] = linked;
  out["loop_radius_m"] = result.loop_radius_m;
  out["loop_pairs_beyond_radius"] = result.loop_pairs_beyond_radius;
  // Timings are logged, not written: the same input gives the same bytes.
  return out.dump(2) + "\n";
}

}  // namespace bimodal
