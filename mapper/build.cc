#include "mapper/build.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include "mapper/build_info.h"
#include "mapper/frames.h"
#include "shared/map/pose_json.h"
#include "shared/util/error.h"
#include "shared/util/log.h"
#include "shared/util/numbers.h"
#include "shared/util/progress.h"
#include "shared/util/timer.h"

namespace bimodal {
namespace {

constexpr uint32_t kCameraId = 1;

// The key frames as a reconstruction's images (features moved out of the
// front end's result), and their verified pairs.
Reconstruction ImagesOfKeyFrames(FrontEndResult* front, std::vector<ImagePair>* pairs) {
  Reconstruction images;
  images.camera = front->camera;
  // Intrinsics from a file are trusted; EXIF's focal length and the default
  // are starting values that bundle adjustment refines (as COLMAP does).
  images.refine_camera = front->camera.source != IntrinsicsSource::kFile;
  for (size_t k = 0; k < front->key_frames.size(); ++k) {
    ReconstructionImage image;
    image.frame = front->key_frames[k].frame;
    image.name = front->frame_names[static_cast<size_t>(image.frame)];
    image.features = std::move(front->key_features[k]);
    image.point_of_keypoint.assign(image.features.keypoints.size(), kNoPoint);
    images.images.push_back(std::move(image));
  }
  for (KeyFramePair& pair : front->pairs) {
    if (!pair.reason.empty()) continue;
    pairs->push_back({pair.key1, pair.key2, std::move(pair.inlier_matches), pair.kind == "loop"});
  }
  return images;
}

// The geotag residuals of the map as written (after drops and the
// adjustment with priors), in image order.
std::vector<double> FinalGeoResiduals(const Reconstruction& r) {
  std::vector<double> residuals;
  for (const ReconstructionImage& image : r.images) {
    if (const std::optional<double> distance = DistanceToGeotag(image)) {
      residuals.push_back(*distance);
    }
  }
  return residuals;
}

// The observation of a track whose descriptor has the least summed squared
// distance to the others' (the medoid).
std::vector<uint8_t> MedoidDescriptor(const Reconstruction& r, const ReconstructionPoint& point) {
  const auto row = [&](const ImageObservation& o) {
    return r.images[static_cast<size_t>(o.image)]
        .features.descriptors.row(o.keypoint)
        .cast<float>();
  };
  size_t best = 0;
  double best_sum = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < point.track.size(); ++i) {
    double sum = 0.0;
    for (size_t j = 0; j < point.track.size(); ++j) {
      if (i != j) sum += (row(point.track[i]) - row(point.track[j])).squaredNorm();
    }
    if (sum < best_sum) best_sum = sum, best = i;
  }
  const auto descriptor =
      r.images[static_cast<size_t>(point.track[best].image)].features.descriptors.row(
          point.track[best].keypoint);
  return {descriptor.data(), descriptor.data() + descriptor.size()};
}

Map ToMap(const Reconstruction& r, const FrontEndResult& front,
          const std::optional<Geodetic>& origin) {
  Map map;
  map.origin = origin;
  map.cameras.push_back({kCameraId, r.camera});
  for (size_t i = 0; i < r.images.size(); ++i) {
    const ReconstructionImage& image = r.images[i];
    if (!image.registered) continue;
    KeyFrame key;
    key.frame_id = static_cast<uint32_t>(image.frame);
    key.name = image.name;
    key.camera_id = kCameraId;
    key.cam_from_map = image.cam_from_world;
    key.geotag = front.geotags[static_cast<size_t>(image.frame)];
    if (origin) key.registration_error = DistanceToGeotag(image);
    key.keypoints = image.features.keypoints;
    key.descriptors = image.features.descriptors;
    key.landmark_ids.reserve(image.point_of_keypoint.size());
    for (const int64_t id : image.point_of_keypoint) {
      key.landmark_ids.push_back(id == kNoPoint ? kNoLandmark : static_cast<uint64_t>(id));
    }
    key.signature = front.key_signatures[i];
    map.key_frames.push_back(std::move(key));
  }
  for (const auto& [id, point] : r.points) {
    Landmark landmark;
    landmark.landmark_id = static_cast<uint64_t>(id);
    landmark.position_in_map = point.position;
    landmark.reprojection_error_px = point.mean_error_px;
    landmark.descriptor = MedoidDescriptor(r, point);
    for (const ImageObservation& o : point.track) {
      landmark.observations.push_back(
          {static_cast<uint32_t>(r.images[static_cast<size_t>(o.image)].frame),
           static_cast<uint32_t>(o.keypoint)});
    }
    map.landmarks.push_back(std::move(landmark));
  }
  return map;
}

// Second pass over the frames: landmark colours from the key frames, and
// every other frame posed from its matches to the key frames around it.
class FrameRegistrar {
 public:
  FrameRegistrar(const Reconstruction& r, const FrontEndResult& front, const BuildOptions& options)
      : r_(r), front_(front), options_(options) {
    for (size_t i = 0; i < r.images.size(); ++i)
      image_of_frame_[r.images[i].frame] = static_cast<int>(i);
  }

  std::vector<FramePose> Run(Map* map) {
    std::map<uint64_t, Landmark*> landmarks;
    for (Landmark& landmark : map->landmarks) landmarks[landmark.landmark_id] = &landmark;
    std::set<uint64_t> coloured;
    std::vector<FramePose> poses;
    FrameSource source(front_.input, front_.max_image_pixels);
    Progress progress("frames posed", front_.frame_names.size());
    Frame frame;
    while (source.Next(&frame)) {
      FramePose pose;
      pose.frame = frame.index;
      pose.name = frame.name;
      const auto key = image_of_frame_.find(frame.index);
      if (key != image_of_frame_.end()) {
        pose.key_frame = true;
        const ReconstructionImage& image = r_.images[static_cast<size_t>(key->second)];
        if (image.registered) {
          pose.registered = true;
          pose.cam_from_map = image.cam_from_world;
          pose.reason = "key frame";
          Colour(frame.image, image, landmarks, &coloured);
        } else if (options_.register_frames) {
          Register(frame, &pose);  // posed like any other frame, outside the map
          pose.reason = "key frame not in the map; " + pose.reason;
        } else {
          pose.reason = "key frame not in the map";
        }
      } else if (options_.register_frames) {
        Register(frame, &pose);
      } else {
        pose.reason = "not posed (frame registration off)";
      }
      poses.push_back(std::move(pose));
      progress.Advance();
    }
    return poses;
  }

 private:
  void Colour(const cv::Mat& bgr, const ReconstructionImage& image,
              const std::map<uint64_t, Landmark*>& landmarks, std::set<uint64_t>* coloured) const {
    for (size_t k = 0; k < image.point_of_keypoint.size(); ++k) {
      const int64_t id = image.point_of_keypoint[k];
      if (id == kNoPoint || !coloured->insert(static_cast<uint64_t>(id)).second) continue;
      const Keypoint& point = image.features.keypoints[k];
      const int x = std::clamp(static_cast<int>(std::lround(point.x)), 0, bgr.cols - 1);
      const int y = std::clamp(static_cast<int>(std::lround(point.y)), 0, bgr.rows - 1);
      const cv::Vec3b pixel = bgr.at<cv::Vec3b>(y, x);
      landmarks.at(static_cast<uint64_t>(id))->rgb = {pixel[2], pixel[1], pixel[0]};
    }
  }

  // The registered key frames nearest in the sequence: the one the frame
  // follows and the next (by the front end's key_of_frame).
  std::vector<int> Neighbours(int frame) const {
    std::vector<int> out;
    const int key = front_.key_of_frame[static_cast<size_t>(frame)];
    for (const int k : {key, key + 1, key - 1, key + 2}) {
      if (k < 0 || static_cast<size_t>(k) >= r_.images.size()) continue;
      if (r_.images[static_cast<size_t>(k)].registered) out.push_back(k);
      if (out.size() == 2) break;
    }
    return out;
  }

  void Register(const Frame& frame, FramePose* pose) const {
    const std::vector<int> neighbours = Neighbours(frame.index);
    if (neighbours.empty()) {
      pose->reason = "no registered key frame near it";
      return;
    }
    const Features features = ExtractGridSift(frame.image, options_.front_end.features);
    std::vector<Eigen::Vector2d> pixels;
    std::vector<Eigen::Vector3d> points;
    std::set<std::pair<int, int64_t>> used;  // (keypoint, point)
    for (const int k : neighbours) {
      const ReconstructionImage& image = r_.images[static_cast<size_t>(k)];
      for (const FeatureMatch& m : MatchDescriptors(
               features.descriptors, image.features.descriptors, options_.front_end.matching)) {
        const int64_t id = image.point_of_keypoint[static_cast<size_t>(m.index2)];
        if (id == kNoPoint || !used.insert({m.index1, id}).second) continue;
        const Keypoint& keypoint = features.keypoints[static_cast<size_t>(m.index1)];
        pixels.emplace_back(keypoint.x, keypoint.y);
        points.push_back(r_.points.at(id).position);
      }
    }
    AbsolutePoseOptions absolute = options_.frame_pose;
    absolute.ransac.seed = options_.sfm.seed + static_cast<uint64_t>(frame.index);
    absolute.estimate_covariance = false;
    const AbsolutePoseResult result = EstimateAbsolutePose(r_.camera, pixels, points, absolute);
    if (!result.success || result.num_inliers < static_cast<size_t>(options_.min_frame_inliers)) {
      pose->reason =
          std::to_string(pixels.size()) + " 2D-3D matches to key frames, " +
          (result.success ? std::to_string(result.num_inliers) + " inliers, fewer than " +
                                std::to_string(options_.min_frame_inliers)
                          : result.reason);
      return;
    }
    pose->registered = true;
    pose->cam_from_map = result.cam_from_world;
    pose->inliers = static_cast<int>(result.num_inliers);
    pose->reason = "P3P: " + std::to_string(result.num_inliers) + " of " +
                   std::to_string(pixels.size()) + " 2D-3D matches, " +
                   std::to_string(result.rms_error_px) + " px rms";
  }

  const Reconstruction& r_;
  const FrontEndResult& front_;
  const BuildOptions& options_;
  std::map<int, int> image_of_frame_;
};

// Geo-registration of the largest component, the other components its
// geotags place beside it, the runs of key frames the map carried away from
// their geotags joined again by them, what is still off dropped, and the
// adjustment with geotag priors. Sets `origin` on success.
void PlaceInEnu(const BuildOptions& options, const FrontEndResult& front, IncrementalSfmResult* sfm,
                BuildResult* result, std::optional<Geodetic>* origin) {
  Reconstruction& r = sfm->components.front();
  const auto geotags_of = [&](const Reconstruction& component) {
    std::vector<std::optional<Geotag>> tags;
    for (const ReconstructionImage& image : component.images) {
      tags.push_back(front.geotags[static_cast<size_t>(image.frame)]);
    }
    return tags;
  };
  const std::vector<std::optional<Geotag>> geotags = geotags_of(r);
  if (std::any_of(geotags.begin(), geotags.end(),
                  [](const auto& tag) { return tag.has_value(); })) {
    result->geo = GeoRegister(&r, geotags, options.geo);
    if (result->geo->success) {
      *origin = result->geo->origin;
      LogInfo() << "geo-registered: " << result->geo->inliers << " of " << result->geo->geotags
                << " geotags inliers, " << result->geo->rms_error_m << " m rms"
                << ", up-vector prior: " << UpPriorMethodName(result->geo->up_prior_method) << " ("
                << result->geo->tilt_correction_deg << " deg)";
      // The other components join the map where their own geotags place
      // them in the same ENU frame. One video, one camera: where the
      // intrinsics are refined, the largest component's are kept and the
      // adjustment below refines them over all.
      GeoRegisterOptions same_origin = options.geo;
      same_origin.origin = *origin;
      for (size_t c = 1; c < sfm->components.size(); ++c) {
        Reconstruction& other = sfm->components[c];
        const GeoRegisterResult placed = GeoRegister(&other, geotags_of(other), same_origin);
        if (!placed.success) {
          LogWarning() << "component " << c << " (" << other.NumRegistered()
                       << " key frames) left out of the map: " << placed.reason;
          continue;
        }
        MergeComponent(other, &r);
        result->merged_components.push_back(static_cast<int>(c));
        LogInfo() << "component " << c << " (" << other.NumRegistered()
                  << " key frames) joins the map by its geotags (" << placed.rms_error_m
                  << " m rms)";
      }
      result->rejoined_runs = RejoinGeotagOutlierRuns(geotags_of(r), same_origin, &r);
      DropGeotagOutliers(options.geo.max_error_m, &r, &result->key_frame_outcomes);
      BundleAdjustmentOptions adjustment = options.sfm.bundle_adjustment;
      adjustment.use_priors = true;
      result->geo_adjustment = BundleAdjust(&r, {}, adjustment);
      if (!result->geo_adjustment->success) {
        LogWarning() << "the adjustment with geotag priors failed ("
                     << result->geo_adjustment->message
                     << "); the map keeps the similarity's poses";
      }
      FilterPoints(&r, {}, options.sfm.filter_max_error_px, options.sfm.filter_min_angle_deg);
      result->final_geo_residuals_m = FinalGeoResiduals(r);
    } else {
      LogWarning() << "not geo-registered: " << result->geo->reason
                   << "; the map stays in the reconstruction's own frame";
    }
  }
}

// The options and inputs the map records (BuildInfo).
BuildInfo DescribeBuild(const BuildOptions& options) {
  BuildInfo build = NewBuildInfo();
  build.inputs = DescribeInput(options.front_end.input);
  const KeyFrameOptions& keys = options.front_end.key_frames;
  const GridSiftOptions& features = options.front_end.features;
  build.parameters = {
      {"min_shared_last", std::to_string(keys.min_shared_last)},
      {"min_shared_before", std::to_string(keys.min_shared_before)},
      {"patience", std::to_string(keys.patience)},
      {"every_frame", keys.every_frame ? "true" : "false"},
      {"min_per_cell", std::to_string(features.min_per_cell)},
      {"grid", std::to_string(features.grid_rows) + "x" + std::to_string(features.grid_cols)},
      {"max_features", std::to_string(features.max_features)},
      {"max_image_size", std::to_string(features.max_image_size)},
      {"root_sift", features.root_sift ? "true" : "false"},
      {"signature", SignatureKindName(options.front_end.signature.kind)},
      {"word_bits", std::to_string(options.front_end.signature.word_bits)},
      {"loop_radius_m", FormatShortest(options.front_end.loop_radius_m)},
      {"seed", std::to_string(options.sfm.seed)},
      {"intrinsics", options.front_end.intrinsics_path},
      {"geotags", options.front_end.geotags_path}};
  for (const std::string& path :
       {options.front_end.intrinsics_path, options.front_end.geotags_path}) {
    if (!path.empty()) {
      for (InputRecord& record : DescribeInput(path)) build.inputs.push_back(record);
    }
  }
  return build;
}

}  // namespace

void BuildOptions::Check() const {
  front_end.Check();
  sfm.Check();
  geo.Check();
  frame_pose.Check();
  CheckOption(min_frame_inliers >= 4, "min_frame_inliers must be >= 4");
}

BuildResult RunBuild(const BuildOptions& options) {
  options.Check();
  BuildResult result;
  Timer timer;
  result.front_end = RunFrontEnd(options.front_end);
  FrontEndResult& front = result.front_end;
  result.seconds_front_end = timer.ElapsedSeconds();

  const Timer sfm_timer;
  std::vector<ImagePair> pairs;
  const Reconstruction images = ImagesOfKeyFrames(&front, &pairs);
  IncrementalSfmResult sfm = RunIncrementalSfm(images, pairs, options.sfm);
  result.seconds_sfm = sfm_timer.ElapsedSeconds();
  result.components = sfm.reports;
  result.key_frame_outcomes = sfm.outcomes;
  if (sfm.components.empty()) {
    throw InputError(front.input, 0, "reconstruction",
                     "nothing could be reconstructed from " +
                         std::to_string(front.key_frames.size()) + " key frames: " + sfm.reason);
  }
  const Timer geo_timer;
  std::optional<Geodetic> origin;
  PlaceInEnu(options, front, &sfm, &result, &origin);
  Reconstruction& r = sfm.components.front();
  LogInfo() << "map: " << r.NumRegistered() << " of " << r.images.size() << " key frames, "
            << r.points.size() << " points, from " << 1 + result.merged_components.size() << " of "
            << sfm.components.size() << " component(s)";
  result.seconds_geo = geo_timer.ElapsedSeconds();

  for (size_t i = 0; i < r.images.size(); ++i) {
    if (r.images[i].registered) continue;
    ImageOutcome& outcome = result.key_frame_outcomes[i];
    if (outcome.component > 0) outcome.reason += "; its component is not in the map";
    LogWarning() << "key frame " << r.images[i].name << " not in the map: " << outcome.reason;
  }
  result.map = ToMap(r, front, origin);
  const Timer frames_timer;
  result.frames = FrameRegistrar(r, front, options).Run(&result.map);
  for (const FramePose& pose : result.frames) {
    if (!pose.registered && (options.register_frames || pose.key_frame)) {
      LogWarning() << "frame " << pose.name << " not posed: " << pose.reason;
    }
  }
  result.seconds_frames = frames_timer.ElapsedSeconds();
  result.map.build = DescribeBuild(options);
  if (!result.final_geo_residuals_m.empty()) {
    RecordRegistrationRms(result.final_geo_residuals_m, &result.map.build);
  }
  result.map.Check(front.input);
  return result;
}

std::string BuildReportJson(const BuildResult& result) {
  using nlohmann::json;
  const FrontEndResult& front = result.front_end;
  json out;
  out["input"] = front.input;
  out["frames"] = front.frame_names.size();
  out["key_frames"] = front.key_frames.size();
  out["calibrated"] = front.calibrated;
  const Camera& camera = result.map.cameras.front().camera;
  out["camera"] = {{"source", IntrinsicsSourceName(camera.source)},
                   {"fx", camera.fx},
                   {"fy", camera.fy},
                   {"cx", camera.cx},
                   {"cy", camera.cy},
                   {"distortion", camera.distortion}};
  int linked = 0;
  for (const KeyFramePair& pair : front.pairs) linked += pair.reason.empty() ? 1 : 0;
  out["key_frame_pairs"] = {{"matched", front.pairs.size()}, {"linked", linked}};
  json components = json::array();
  for (const SfmComponentReport& c : result.components) {
    components.push_back({{"images", c.images},
                          {"points", c.points},
                          {"initial_pair", {c.initial_image1, c.initial_image2}},
                          {"initial_angle_deg", c.initial_angle_deg},
                          {"mean_reprojection_error_px", c.mean_error_px},
                          {"local_adjustments", c.local_adjustments},
                          {"global_adjustments", c.global_adjustments}});
  }
  out["components"] = components;
  out["merged_components"] = result.merged_components;
  json rejoined = json::array();
  for (const RejoinedRun& run : result.rejoined_runs) {
    rejoined.push_back({{"first_key_frame", run.first_key_frame},
                        {"last_key_frame", run.last_key_frame},
                        {"pass", run.pass},
                        {"key_frames", run.key_frames.size()},
                        {"inliers", run.inliers},
                        {"rms_error_m", run.rms_error_m}});
  }
  out["rejoined_runs"] = rejoined;
  out["registered_key_frames"] = result.map.key_frames.size();
  out["landmarks"] = result.map.landmarks.size();
  double error_sum = 0.0;
  size_t observations = 0;
  for (const Landmark& landmark : result.map.landmarks) {
    error_sum += landmark.reprojection_error_px * static_cast<double>(landmark.observations.size());
    observations += landmark.observations.size();
  }
  out["observations"] = observations;
  out["mean_reprojection_error_px"] =
      observations > 0 ? error_sum / static_cast<double>(observations) : 0.0;
  if (result.geo) {
    const GeoRegisterResult& geo = *result.geo;
    json g = {{"success", geo.success}, {"geotags", geo.geotags}, {"inliers", geo.inliers}};
    if (geo.success) {
      g["origin"] = {
          {"lat", geo.origin.lat_deg}, {"lon", geo.origin.lon_deg}, {"alt", geo.origin.alt_m}};
      g["scale"] = geo.enu_from_world.scale;
      g["rms_error_m"] = geo.rms_error_m;
      g["up_prior"] = UpPriorMethodName(geo.up_prior_method);
      g["tilt_correction_deg"] = geo.tilt_correction_deg;
      g["residuals_m"] = geo.residuals_m;                     // of the similarity alone
      g["final_residuals_m"] = result.final_geo_residuals_m;  // of the map as written
    } else {
      g["reason"] = geo.reason;
    }
    if (result.geo_adjustment) {
      g["adjustment"] = {{"initial_rms_px", result.geo_adjustment->initial_rms_px},
                         {"final_rms_px", result.geo_adjustment->final_rms_px},
                         {"iterations", result.geo_adjustment->iterations}};
    }
    out["geo_registration"] = g;
  }
  json frames = json::array();
  int posed = 0;
  for (const FramePose& pose : result.frames) {
    json f = {{"frame", pose.frame},
              {"name", pose.name},
              {"key_frame", pose.key_frame},
              {"registered", pose.registered},
              {"reason", pose.reason}};
    if (pose.registered) {
      f["pose"] = PoseJson(pose.cam_from_map);
      ++posed;
    }
    frames.push_back(f);
  }
  out["frames_posed"] = posed;
  out["frame_poses"] = frames;
  json outcomes = json::array();
  std::map<int, const RejoinedRun*> run_of;  // key frame -> its run joined again
  for (const RejoinedRun& run : result.rejoined_runs) {
    for (const int k : run.key_frames) run_of[k] = &run;
  }
  for (size_t k = 0; k < result.key_frame_outcomes.size(); ++k) {
    json outcome = {{"key_frame", k},
                    {"name", front.frame_names[static_cast<size_t>(front.key_frames[k].frame)]},
                    {"component", result.key_frame_outcomes[k].component},
                    {"reason", result.key_frame_outcomes[k].reason}};
    if (const auto run = run_of.find(static_cast<int>(k)); run != run_of.end()) {
      outcome["rejoined"] = run->second->description;
    }
    outcomes.push_back(outcome);
  }
  out["key_frame_outcomes"] = outcomes;
  out["seconds"] = {{"front_end", result.seconds_front_end},
                    {"sfm", result.seconds_sfm},
                    {"geo_registration", result.seconds_geo},
                    {"frames", result.seconds_frames}};
  return out.dump(2) + "\n";
}

}  // namespace bimodal
