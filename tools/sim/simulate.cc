#include "tools/sim/simulate.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "shared/camera/intrinsics_io.h"
#include "shared/map/colmap_io.h"
#include "shared/map/map.h"
#include "shared/radio/model_file.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/log.h"
#include "shared/util/numbers.h"
#include "shared/util/progress.h"
#include "shared/util/timer.h"
#include "tools/sim/city.h"
#include "tools/sim/exif_writer.h"
#include "tools/sim/gps.h"
#include "tools/sim/landmarks.h"
#include "tools/sim/paths.h"
#include "tools/sim/radio_sim.h"
#include "tools/sim/render.h"
#include "tools/sim/shots.h"

namespace bimodal {
namespace {

namespace fs = std::filesystem;
constexpr double kDegToRad = M_PI / 180.0;

// Seed streams, one per purpose.
enum Stream : uint64_t {
  kCityStream = 1,
  kOccluderTextureStream,
  kFrameStream,
  kGpsStream,
  kShotStream,
  kTrackStream,
  kCellStream,
  kShadowingStream,
  kReportStream,
  kShotChoiceStream,
};

// The output folder, built beside the target and renamed into place.
class StagingFolder {
 public:
  StagingFolder(const std::string& target, bool overwrite) {
    std::error_code error;
    fs::path path = fs::path(target).lexically_normal();
    if (!path.has_filename()) path = path.parent_path();  // "out/" is "out"
    target_ = path.string();
    const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, error)) {
      throw IoError(target,
                    "the folder it would go into, '" + parent.string() + "', does not exist");
    }
    if (fs::exists(path, error)) {
      if (!fs::is_directory(path, error)) throw IoError(target, "exists and is not a folder");
      if (!fs::is_empty(path, error) && !overwrite) {
        throw IoError(target, "exists and is not empty (use --force to replace it)");
      }
    }
    staging_ = target_ + ".partial-" + std::to_string(::getpid());
    fs::remove_all(staging_, error);
    if (!fs::create_directories(staging_, error)) {
      throw IoError(staging_, "cannot create the output folder: " + error.message());
    }
  }
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;
  ~StagingFolder() {
    if (!committed_) {
      std::error_code error;
      fs::remove_all(staging_, error);
    }
  }

  std::string Path(const std::string& relative) const { return staging_ + "/" + relative; }
  void MakeFolder(const std::string& relative) const {
    std::error_code error;
    fs::create_directories(Path(relative), error);
    if (error) throw IoError(Path(relative), "cannot create folder: " + error.message());
  }

  uint64_t Bytes() const {
    uint64_t bytes = 0;
    std::error_code error;
    for (fs::recursive_directory_iterator it(staging_, error), end; !error && it != end;
         it.increment(error)) {
      if (it->is_regular_file(error)) bytes += it->file_size(error);
    }
    if (error) throw IoError(staging_, "cannot list the output: " + error.message());
    return bytes;
  }

  // Swaps the staged folder in; the previous one is removed only after.
  void Commit() {
    std::error_code error;
    const std::string old = target_ + ".old-" + std::to_string(::getpid());
    const bool had_old = fs::exists(target_, error);
    if (had_old) {
      fs::rename(target_, old, error);
      if (error)
        throw IoError(target_, "cannot move the previous output aside: " + error.message());
    }
    fs::rename(staging_, target_, error);
    if (error) {
      std::string message = "cannot rename the new output into place: " + error.message();
      if (had_old) {
        fs::rename(old, target_, error);
        message +=
            error ? "; the previous output is left at " + old : "; the previous output is kept";
      }
      throw IoError(target_, message);
    }
    committed_ = true;
    if (had_old) fs::remove_all(old, error);
  }

 private:
  std::string target_;
  std::string staging_;
  bool committed_ = false;
};

// A JPEG; with `camera`, carrying the EXIF a phone writes (exif_writer.h).
void WriteJpeg(const std::string& path, const cv::Mat& image, int quality,
               const Camera* camera = nullptr) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw IoError(path, "cannot encode JPEG");
  }
  if (camera != nullptr) bytes = WithCameraExif(bytes, *camera, path);
  WriteFileAtomically(path,
                      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

RenderOptions Imaging(const ImagingOptions& imaging, Random& random) {
  RenderOptions options;
  options.exposure_gain =
      random.Uniform(1.0 - imaging.exposure_jitter, 1.0 + imaging.exposure_jitter);
  options.blur_sigma_px = imaging.blur_sigma_px;
  options.noise_sigma = imaging.noise_sigma;
  options.noise_seed = random.NextU64();
  return options;
}

std::string Text(double value) { return FormatShortest(value); }

// Lat/lon with 1e-9 degree (0.1 mm) resolution, as surveyed tables give them.
std::string Degrees(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9f", value);
  return text;
}

struct Shot {
  std::string image;  // relative to the output folder
  std::string report_id;
  std::string track_id;  // "" for a standalone shot
  double time_s = 0.0;
  ShotPose pose;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  bool occluded = false;
  double occluded_fraction = 0.0;
};

struct ReportTruth {
  Report report;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
};

class Simulator {
 public:
  Simulator(const SimulationOptions& options, StagingFolder& out)
      : options_(options), out_(out), frame_(options.scene.origin) {}

  SimulationSummary Run() {
    const PhotoLibrary photos = LoadPhotoLibrary(options_.scene.texture_folder);
    if (photos.photos.empty()) {
      LogWarning() << "no photographs in \"" << options_.scene.texture_folder
                   << "\": procedural facades";
    }
    summary_.photo_textures = static_cast<int>(photos.photos.size());
    LogInfo() << "building the scene";
    city_ = MakeCity(options_.scene, photos, StreamSeed(options_.seed, kCityStream));
    Random occluder_random(StreamSeed(options_.seed, kOccluderTextureStream));
    occluder_textures_ = AddOccluderTextures(city_.scene, occluder_random);
    summary_.quads = static_cast<int>(city_.scene.quads.size());
    landmarks_ = FacadeLandmarks(city_.scene, TruthLandmarkOptions());
    summary_.facades = city_.facades;
    MakeRadioNetwork();  // first: its options may still fail on the city's real area
    WriteVideo();
    MakeShots();
    MakeReports();
    WriteTables();
    WriteTruthModels();
    WriteFileAtomically(out_.Path("scenario.json"), OptionsToJson(options_));
    return summary_;
  }

 private:
  void WriteVideo() {
    const VideoOptions& video = options_.video;
    const Camera camera = MakeCamera(video.camera);
    const std::vector<Eigen::Vector2d> route =
        VideoRoute(city_.streets, options_.scene.layout, video.lane_offset_m);
    route_ = SampleRoute(route, video.frames, video.speed_mps, 3.0);
    summary_.route_length_m = route_.back().time_s * video.speed_mps;
    summary_.frames = video.frames;
    const double frame_rate = (video.frames - 1) / std::max(1e-9, route_.back().time_s);
    summary_.frame_rate_hz = frame_rate;
    WriteIntrinsics(out_.Path("camera.yml"), camera);
    if (video.write_frames) out_.MakeFolder("frames");
    cv::VideoWriter writer;
    if (video.write_video) {
      const std::string path = out_.Path("video.mp4");
      if (!writer.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                       frame_rate, cv::Size(camera.width, camera.height))) {
        throw IoError(path, "cannot open an MPEG-4 video writer (OpenCV's FFmpeg backend)");
      }
    }
    for (const RouteSample& sample : route_) {
      frame_poses_.push_back(
          CamFromWorldLooking({sample.position.x(), sample.position.y(), video.camera_height_m},
                              sample.travel_heading_rad + video.yaw_offset_deg * kDegToRad,
                              video.pitch_deg * kDegToRad, 0.0));
    }
    frame_observations_.resize(route_.size());
    // Frames are rendered a batch at a time on all cores (each from its own
    // seed, so the result does not depend on the thread count) and written
    // in order.
    const size_t batch = 4 * static_cast<size_t>(std::max(1, cv::getNumThreads()));
    std::vector<cv::Mat> images(batch);
    Progress progress("frames", route_.size());
    for (size_t first = 0; first < route_.size(); first += batch) {
      const size_t count = std::min(batch, route_.size() - first);
      cv::parallel_for_(cv::Range(0, static_cast<int>(count)), [&](const cv::Range& range) {
        for (int i = range.start; i < range.end; ++i) {
          const size_t k = first + static_cast<size_t>(i);
          Random random(StreamSeed(options_.seed, kFrameStream, k));
          RenderedView view =
              Render(city_.scene, camera, frame_poses_[k], Imaging(video.imaging, random));
          frame_observations_[k] = ObserveLandmarks(landmarks_, camera, frame_poses_[k], view);
          images[static_cast<size_t>(i)] = std::move(view.image);
        }
      });
      for (size_t i = 0; i < count; ++i) {
        if (video.write_frames) {
          WriteJpeg(out_.Path("frames/" + FrameName(first + i)), images[i],
                    video.imaging.jpeg_quality);
        }
        if (writer.isOpened()) writer.write(images[i]);
        progress.Advance();
      }
    }
    writer.release();
    if (video.write_video) CheckVideo(out_.Path("video.mp4"), route_.size());
  }

  // cv::VideoWriter reports no write errors: read the file back.
  static void CheckVideo(const std::string& path, size_t frames) {
    cv::VideoCapture capture(path, cv::CAP_FFMPEG);
    const double count = capture.isOpened() ? capture.get(cv::CAP_PROP_FRAME_COUNT) : 0.0;
    if (count != static_cast<double>(frames)) {
      throw IoError(path, "the video holds " + FormatShortest(count) + " frames, not " +
                              std::to_string(frames) + " (disk full?)");
    }
  }

  static std::string FrameName(size_t k) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%05zu.jpg", k);
    return name;
  }

  static std::string ShotName(size_t index) {
    char name[32];
    std::snprintf(name, sizeof(name), "shots/shot_%04zu.jpg", index);
    return name;
  }

  void RenderShot(Shot& shot, Random& random) {
    const ShotOptions& options = options_.shots;
    std::vector<TexturedQuad> occluders;
    if (shot.occluded) {
      occluders = PlaceOccluders(city_, occluder_textures_, shot.pose, options, random);
    }
    RenderOptions imaging = Imaging(options.imaging, random);
    if (random.Uniform() < options.lighting_share) {  // dusk or glare
      imaging.exposure_gain =
          random.Uniform() < 0.5 ? random.Uniform(0.4, 0.7) : random.Uniform(1.4, 1.9);
      imaging.gamma = random.Uniform(0.7, 1.4);
    }
    const RenderedView view =
        Render(city_.scene, shot.pose.camera, shot.pose.cam_from_world, imaging, &occluders);
    shot.occluded_fraction = OccludedFraction(view, static_cast<int>(city_.scene.quads.size()));
    WriteJpeg(out_.Path(shot.image), view.image, options.imaging.jpeg_quality, &shot.pose.camera);
  }

  void MakeShots() {
    const ShotOptions& options = options_.shots;
    const Camera phone = MakeCamera(options.camera);
    out_.MakeFolder("shots");
    WriteIntrinsics(out_.Path("shots/camera.yml"), phone);
    // Which standalone shots get occluders: exactly `occluded` of them.
    std::vector<int> order(static_cast<size_t>(options.count));
    for (int i = 0; i < options.count; ++i) order[static_cast<size_t>(i)] = i;
    Random choice(StreamSeed(options_.seed, kShotChoiceStream));
    for (size_t i = order.size(); i > 1; --i) {
      std::swap(order[i - 1], order[static_cast<size_t>(choice.UniformInt(0, i - 1))]);
    }
    std::vector<bool> occluded(order.size(), false);
    for (int i = 0; i < options.occluded; ++i) occluded[static_cast<size_t>(order[i])] = true;

    const int track_shots = options.per_track * options_.tracks.count;
    Progress progress("shots", static_cast<size_t>(options.count + track_shots));
    // Standalone shots in parallel, each from its own seed.
    shots_.resize(static_cast<size_t>(options.count));
    cv::parallel_for_(cv::Range(0, options.count), [&](const cv::Range& range) {
      for (int i = range.start; i < range.end; ++i) {
        Random random(StreamSeed(options_.seed, kShotStream, static_cast<uint64_t>(i)));
        Shot& shot = shots_[static_cast<size_t>(i)];
        shot.image = ShotName(static_cast<size_t>(i));
        char id[32];
        std::snprintf(id, sizeof(id), "s%04d", i);
        shot.report_id = id;
        shot.pose = SampleShotPose(city_, options, phone, std::nullopt, random);
        shot.position = CameraCenterInWorld(shot.pose.cam_from_world).head<2>();
        shot.occluded = occluded[static_cast<size_t>(i)];
        RenderShot(shot, random);
      }
    });
    for (const Shot& shot : shots_) {
      reports_.push_back(
          {Report{shot.report_id, std::nullopt, std::nullopt, {}, 0}, shot.position});
      progress.Advance();
    }
    MakeTracks(phone, progress);
    for (const Shot& shot : shots_) summary_.occluded_shots += shot.occluded ? 1 : 0;
    summary_.shots = static_cast<int>(shots_.size());
  }

  void MakeTracks(const Camera& phone, Progress& progress) {
    const TrackOptions& tracks = options_.tracks;
    for (int t = 0; t < tracks.count; ++t) {
      Random random(StreamSeed(options_.seed, kTrackStream, static_cast<uint64_t>(t)));
      char track_id[16];
      std::snprintf(track_id, sizeof(track_id), "t%02d", t);
      const bool driving = random.Uniform() < tracks.driving_share;
      const std::vector<TrackPoint> points = MakeTrack(city_, tracks, driving, random);
      const size_t first_report = reports_.size();
      for (size_t k = 0; k < points.size(); ++k) {
        char id[48];
        std::snprintf(id, sizeof(id), "%s-%04zu", track_id, k);
        reports_.push_back(
            {Report{id, std::string(track_id), points[k].time_s, {}, 0}, points[k].position});
      }
      // Shots now and then: evenly spread over the track.
      const int per_track = options_.shots.per_track;
      for (int j = 0; j < per_track; ++j) {
        const size_t k = static_cast<size_t>((j + 0.5) * points.size() / per_track);
        Shot shot;
        shot.image = ShotName(shots_.size());
        shot.report_id = reports_[first_report + k].report.report_id;
        shot.track_id = track_id;
        shot.time_s = points[k].time_s;
        shot.position = points[k].position;
        shot.pose = SampleShotPose(city_, options_.shots, phone, shot.position, random);
        RenderShot(shot, random);
        shots_.push_back(std::move(shot));
        progress.Advance();
      }
    }
    summary_.tracks = tracks.count;
  }

  // The cells over the city's area and their shadowing fields.
  void MakeRadioNetwork() {
    RadioSimOptions radio = options_.radio;
    radio.area_min_in_enu = city_.area_min;
    radio.area_max_in_enu = city_.area_max;
    radio.Check();
    cells_ = MakeCellLayout(radio, frame_, StreamSeed(options_.seed, kCellStream));
    LogDistanceOptions model_options;
    model_options.shadowing_sigma_db = radio.shadowing_sigma_db;
    radio_ = std::make_unique<RadioSimulator>(cells_.cells,
                                              std::make_shared<LogDistanceModel>(model_options),
                                              radio, StreamSeed(options_.seed, kShadowingStream));
  }

  void MakeReports() {
    Random random(StreamSeed(options_.seed, kReportStream));
    for (ReportTruth& truth : reports_) {
      Report report = radio_->MakeReport(truth.report.report_id, truth.position, random);
      report.track_id = truth.report.track_id;
      report.time_s = truth.report.time_s;
      truth.report = std::move(report);
    }
    WriteCellsCsv(out_.Path("cells.csv"), cells_.records);
    summary_.cells = static_cast<int>(cells_.records.size());
    summary_.reports = static_cast<int>(reports_.size());
  }

  void WriteTables() {
    std::vector<Report> reports;
    reports.reserve(reports_.size());
    for (const ReportTruth& truth : reports_) reports.push_back(truth.report);
    WriteReportsCsv(out_.Path("reports.csv"), reports);

    std::string shots = "image,report_id,track_id,time_s\n";
    std::string occlusion = "image,occluded_fraction\n";
    for (const Shot& shot : shots_) {
      shots += shot.image + "," + shot.report_id + "," + shot.track_id + "," +
               (shot.track_id.empty() ? "" : Text(shot.time_s)) + "\n";
      char fraction[16];
      std::snprintf(fraction, sizeof(fraction), "%.4f", shot.occluded_fraction);
      occlusion += shot.image + "," + fraction + "\n";
    }
    WriteFileAtomically(out_.Path("shots.csv"), shots);
    out_.MakeFolder("truth");
    WriteFileAtomically(out_.Path("truth/occlusion.csv"), occlusion);

    std::string truth = "report_id,lat,lon,track_id,time_s\n";
    for (const ReportTruth& report : reports_) {
      const Geodetic where = frame_.ToGeodetic({report.position.x(), report.position.y(), 0.0});
      truth += report.report.report_id + "," + Degrees(where.lat_deg) + "," +
               Degrees(where.lon_deg) + "," + report.report.track_id.value_or("") + "," +
               (report.report.time_s ? Text(*report.report.time_s) : "") + "\n";
    }
    WriteFileAtomically(out_.Path("truth/truth.csv"), truth);
    WriteRadioModel();
    WriteGeotags();
  }

  // The model the reports were drawn with, as the localizer's radio model
  // file: log-distance with the cells' own P0 and n (in cells.csv), the
  // shadowing sigma and rho. Not what a user would have, hence under truth/.
  void WriteRadioModel() {
    const RadioSimOptions& radio = options_.radio;
    RadioModelSpec spec;
    spec.kind = PropagationKind::kLogDistance;
    // Per-report fading adds to each cell's own variance: sigma^2 + f^2, and
    // the correlated part rho sigma^2 stays, so rho' = rho sigma^2 / (sigma^2 + f^2).
    const double shadowing = radio.shadowing_sigma_db * radio.shadowing_sigma_db;
    const double total = shadowing + radio.fading_sigma_db * radio.fading_sigma_db;
    spec.log_distance.shadowing_sigma_db = std::sqrt(total);
    spec.shadowing_correlation =
        total > 0.0 ? radio.shadowing_correlation * shadowing / total : 0.0;
    spec.receiver_height_m = radio.receiver_height_m;
    spec.source =
        "simulate: the model the reports were drawn with (P0 and n per cell in cells.csv; "
        "sigma and rho include the fading): shadowing sigma " +
        Text(radio.shadowing_sigma_db) + " dB, rho " + Text(radio.shadowing_correlation) +
        ", fading " + Text(radio.fading_sigma_db) + " dB, quantisation " +
        Text(radio.quantization_step_db) + " dB, sensitivity " + Text(radio.sensitivity_dbm) +
        " dBm, saturation " + Text(radio.saturation_dbm) + " dBm, shadowing decorrelation " +
        Text(radio.decorrelation_distance_m) + " m";
    WriteFileAtomically(out_.Path("truth/radio-model.json"), RadioModelJson(spec));
  }

  // GPS fixes at gps_rate_hz, each on the frame nearest its time.
  void WriteGeotags() {
    const VideoOptions& video = options_.video;
    std::vector<size_t> frames;
    std::vector<double> times;
    const double duration = route_.back().time_s;
    for (int k = 0; k * (1.0 / video.gps_rate_hz) <= duration + 1e-9; ++k) {
      const double t = k / video.gps_rate_hz;
      const size_t frame = static_cast<size_t>(std::lround(t * summary_.frame_rate_hz));
      if (frame >= route_.size() || (!frames.empty() && frames.back() == frame)) continue;
      frames.push_back(frame);
      times.push_back(route_[frame].time_s);
    }
    GpsNoiseOptions noise;
    noise.horizontal_sigma_m = video.gps_sigma_m;
    noise.vertical_sigma_m = video.gps_vertical_sigma_m;
    noise.correlation_s = video.gps_correlation_s;
    Random random(StreamSeed(options_.seed, kGpsStream));
    const std::vector<Eigen::Vector3d> errors = GpsErrors(times, noise, random);
    std::string csv = "frame,lat,lon,alt,accuracy_m\n";
    for (size_t i = 0; i < frames.size(); ++i) {
      const Eigen::Vector3d centre = CameraCenterInWorld(frame_poses_[frames[i]]) + errors[i];
      const Geodetic tag = frame_.ToGeodetic(centre);
      char alt[32];
      std::snprintf(alt, sizeof(alt), "%.2f", tag.alt_m);
      csv += std::to_string(frames[i]) + "," + Degrees(tag.lat_deg) + "," + Degrees(tag.lon_deg) +
             "," + alt + "," + Text(video.gps_sigma_m) + "\n";
    }
    WriteFileAtomically(out_.Path("geotags.csv"), csv);
    summary_.geotags = static_cast<int>(frames.size());
  }

  // The frames' true poses, and the facade landmarks seen in at least two
  // frames with their exact projections as keypoints.
  void WriteTruthModels() {
    Map frames;
    frames.origin = options_.scene.origin;
    frames.cameras.push_back({1, MakeCamera(options_.video.camera)});
    std::vector<int> seen(landmarks_.size(), 0);
    for (const auto& observations : frame_observations_) {
      for (const LandmarkObservation& observation : observations) {
        ++seen[static_cast<size_t>(observation.landmark)];
      }
    }
    std::vector<uint64_t> landmark_ids(landmarks_.size(), kNoLandmark);
    for (size_t i = 0; i < landmarks_.size(); ++i) {
      if (seen[i] < 2) continue;
      landmark_ids[i] = frames.landmarks.size() + 1;
      Landmark landmark;
      landmark.landmark_id = landmark_ids[i];
      landmark.position_in_map = landmarks_[i].position;
      landmark.rgb = landmarks_[i].rgb;
      frames.landmarks.push_back(std::move(landmark));
    }
    for (size_t k = 0; k < frame_poses_.size(); ++k) {
      KeyFrame key_frame;
      key_frame.frame_id = static_cast<uint32_t>(k + 1);
      key_frame.name = FrameName(k);
      key_frame.camera_id = 1;
      key_frame.cam_from_map = frame_poses_[k];
      for (const LandmarkObservation& observation : frame_observations_[k]) {
        const uint64_t id = landmark_ids[static_cast<size_t>(observation.landmark)];
        if (id == kNoLandmark) continue;
        frames.landmarks[id - 1].observations.push_back(
            {key_frame.frame_id, static_cast<uint32_t>(key_frame.keypoints.size())});
        key_frame.keypoints.push_back({static_cast<float>(observation.pixel.x()),
                                       static_cast<float>(observation.pixel.y()), 0.0f, 0.0f});
        key_frame.landmark_ids.push_back(id);
      }
      frames.key_frames.push_back(std::move(key_frame));
    }
    frames.Check("truth/frames");
    summary_.landmarks = static_cast<int>(frames.landmarks.size());
    WriteColmapText(out_.Path("truth/frames"), frames);
    Map shots;
    shots.origin = options_.scene.origin;
    for (size_t i = 0; i < shots_.size(); ++i) {
      const auto id = static_cast<uint32_t>(i + 1);
      shots.cameras.push_back({id, shots_[i].pose.camera});
      KeyFrame key_frame;
      key_frame.frame_id = id;
      key_frame.name = shots_[i].image;
      key_frame.camera_id = id;
      key_frame.cam_from_map = shots_[i].pose.cam_from_world;
      shots.key_frames.push_back(std::move(key_frame));
    }
    shots.Check("truth/shots");
    WriteColmapText(out_.Path("truth/shots"), shots);
  }

  const SimulationOptions& options_;
  StagingFolder& out_;
  EnuFrame frame_;
  City city_;
  OccluderTextures occluder_textures_;
  std::vector<RouteSample> route_;
  std::vector<Rigid3d> frame_poses_;
  std::vector<TruthLandmark> landmarks_;
  CellLayout cells_;
  std::unique_ptr<RadioSimulator> radio_;
  std::vector<std::vector<LandmarkObservation>> frame_observations_;
  std::vector<Shot> shots_;
  std::vector<ReportTruth> reports_;
  SimulationSummary summary_;
};

}  // namespace

uint64_t StreamSeed(uint64_t seed, uint64_t stream, uint64_t index) {
  return SplitMix64(SplitMix64(SplitMix64(seed) ^ stream) ^ index);
}

SimulationSummary Simulate(const SimulationOptions& options, const std::string& folder,
                           const SimulateRunOptions& run) {
  options.Check();
  const Timer timer;
  StagingFolder out(folder, run.overwrite);
  SimulationSummary summary = Simulator(options, out).Run();
  summary.bytes = out.Bytes();
  out.Commit();
  summary.seconds = timer.ElapsedSeconds();
  return summary;
}

}  // namespace bimodal
