// The simulator end to end: options, GPS errors, truth landmarks, and a tiny
// scenario read back with the project's own readers (the pipeline cannot
// tell it from real data), reproducible from its seed, never half-written.
#include "tools/sim/simulate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "shared/camera/exif.h"
#include "shared/camera/intrinsics_io.h"
#include "shared/geodesy/geodesy.h"
#include "shared/map/colmap_io.h"
#include "shared/radio/model_file.h"
#include "shared/tables/cells.h"
#include "shared/tables/geotags.h"
#include "shared/tables/reports.h"
#include "shared/tables/shots.h"
#include "shared/tables/truth.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "tests/helpers/run_command.h"
#include "tests/helpers/temp_dir.h"
#include "tools/sim/city.h"
#include "tools/sim/gps.h"
#include "tools/sim/landmarks.h"
#include "tools/sim/options.h"
#include "tools/sim/paths.h"
#include "tools/sim/render.h"

namespace bimodal {
namespace {

namespace fs = std::filesystem;

// A scenario of a few seconds: a short street, small images, few shots.
SimulationOptions Tiny() {
  SimulationOptions options = PresetOptions("sample");
  options.scene.block_length_m = 40.0;
  options.video.frames = 16;
  options.video.camera.width = 320;
  options.video.camera.height = 240;
  options.shots.camera.width = 320;
  options.shots.camera.height = 240;
  options.shots.count = 4;
  options.shots.occluded = 2;
  options.shots.per_track = 1;
  options.tracks.count = 1;
  options.tracks.reports = 30;
  return options;
}

// Every regular file under `folder`, relative path -> contents.
std::map<std::string, std::string> ReadTree(const std::string& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_regular_file()) {
      files[fs::relative(entry.path(), folder).string()] = ReadFileToString(entry.path().string());
    }
  }
  return files;
}

TEST(SimulateOptionsTest, JsonRoundTripsAndRefusesUnknownFields) {
  const SimulationOptions city = PresetOptions("city");
  SimulationOptions options = PresetOptions("sample");
  ApplyScenarioJson(OptionsToJson(city), "city.json", options);
  EXPECT_EQ(OptionsToJson(options), OptionsToJson(city));
  EXPECT_EQ(options.scene.layout, "grid");

  ApplyOverride("video.frames=300", options);
  ApplyOverride("scene.layout=street", options);  // not JSON: taken as a string
  ApplyOverride("video.camera.distortion=[0.1,0,0,0]", options);
  EXPECT_EQ(options.video.frames, 300);
  EXPECT_EQ(options.scene.layout, "street");
  EXPECT_EQ(options.video.camera.distortion, std::vector<double>({0.1, 0, 0, 0}));

  const auto expect_error = [](const auto& apply, const std::string& fragment) {
    SimulationOptions o = PresetOptions("sample");
    try {
      apply(o);
      ADD_FAILURE() << "no ConfigError for " << fragment;
    } catch (const ConfigError& error) {
      EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
    }
  };
  expect_error([](SimulationOptions& o) { ApplyOverride("video.frame=3", o); }, "video.frame");
  expect_error([](SimulationOptions& o) { ApplyOverride("video.frames=\"x\"", o); },
               "video.frames");
  expect_error([](SimulationOptions& o) { ApplyOverride("video.frames", o); }, "video.frames");
  expect_error([](SimulationOptions& o) { ApplyOverride(".frames=3", o); }, "empty field name");
  expect_error([](SimulationOptions& o) { ApplyOverride("video..frames=3", o); },
               "empty field name");
  expect_error([](SimulationOptions& o) { ApplyOverride("video.frames=4294967298", o); },
               "out of range");
  expect_error(
      [](SimulationOptions& o) {
        ApplyOverride("video.gps_sigma_m=0", o);
        o.Check();
      },
      "video.gps_sigma_m");
  expect_error(
      [](SimulationOptions& o) { ApplyScenarioJson(R"({"scene": {"blocks": 3}})", "s.json", o); },
      "scene.blocks");
  try {
    SimulationOptions o = PresetOptions("sample");
    ApplyScenarioJson("{\n\"seed\": ", "s.json", o);
    ADD_FAILURE() << "no InputError for JSON cut short";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "s.json");
    EXPECT_EQ(error.line(), 2);
  }
  expect_error([](SimulationOptions&) { PresetOptions("town"); }, "town");
  expect_error(
      [](SimulationOptions& o) {
        o.shots.occluded = o.shots.count + 1;
        o.Check();
      },
      "shots.occluded");
  expect_error(
      [](SimulationOptions& o) {
        o.video.frames = 1;
        o.Check();
      },
      "video.frames");
}

TEST(GpsErrorsTest, GaussMarkovHasItsSigmaAndCorrelation) {
  // 20000 fixes at 1 Hz, tau = 10 s: a = exp(-0.1). The effective number of
  // independent samples for the variance is N (1 - a^2) / (1 + a^2) = 2000,
  // so the sample sigma has a relative standard error of 1.6%: 8% is 5 of
  // them. The lag-k autocorrelation a^k has a standard error below
  // sqrt((1 + a^2) / (1 - a^2) / N) = 0.022: 0.08 bounds it.
  std::vector<double> times(20000);
  for (size_t i = 0; i < times.size(); ++i) times[i] = static_cast<double>(i);
  GpsNoiseOptions options;
  options.horizontal_sigma_m = 3.0;
  options.vertical_sigma_m = 5.0;
  options.correlation_s = 10.0;
  Random random(11);
  const std::vector<Eigen::Vector3d> errors = GpsErrors(times, options, random);
  ASSERT_EQ(errors.size(), times.size());
  for (int axis = 0; axis < 3; ++axis) {
    const double sigma = axis < 2 ? 3.0 : 5.0;
    double sum = 0.0, sum2 = 0.0;
    for (const Eigen::Vector3d& e : errors) sum += e[axis], sum2 += e[axis] * e[axis];
    const double n = static_cast<double>(errors.size());
    const double mean = sum / n;
    const double variance = sum2 / n - mean * mean;
    EXPECT_NEAR(std::sqrt(variance), sigma, 0.08 * sigma) << "axis " << axis;
    for (const int lag : {1, 10}) {
      double covariance = 0.0;
      for (size_t i = lag; i < errors.size(); ++i) {
        covariance += (errors[i][axis] - mean) * (errors[i - lag][axis] - mean);
      }
      covariance /= n - lag;
      EXPECT_NEAR(covariance / variance, std::exp(-lag / 10.0), 0.08)
          << "axis " << axis << " lag " << lag;
    }
  }
  // Without correlation the fixes are independent.
  options.correlation_s = 0.0;
  Random white_random(12);
  const std::vector<Eigen::Vector3d> white = GpsErrors(times, options, white_random);
  double covariance = 0.0, variance = 0.0;
  for (size_t i = 1; i < white.size(); ++i) {
    covariance += white[i].x() * white[i - 1].x();
    variance += white[i].x() * white[i].x();
  }
  EXPECT_LT(std::abs(covariance / variance), 0.03);  // 4 standard errors of 1/sqrt(N)
}

TEST(TruthLandmarksTest, ObservationsAreVisibleFacadePointsAtTheirProjections) {
  // Every observation must be a point the ray caster sees from the camera
  // (IsPointVisible, 1% depth tolerance as ObserveLandmarks uses), and of
  // the landmarks IsPointVisible sees at least 95% must be observed: they
  // differ only where a landmark sits within a pixel of an occluding edge.
  SceneOptions scene = Tiny().scene;
  scene.texture_folder = "";  // procedural: the test does not need opencv-doc
  const City city = MakeCity(scene, LoadPhotoLibrary(""), 5);
  const std::vector<TruthLandmark> landmarks = FacadeLandmarks(city.scene, TruthLandmarkOptions());
  ASSERT_GT(landmarks.size(), 100u);
  const Camera camera = MakeCamera(Tiny().video.camera);
  const Rigid3d pose = CamFromWorldLooking({-10.0, -3.0, 1.6}, 0.6, 0.05, 0.0);
  const RenderedView view = Render(city.scene, camera, pose, RenderOptions());
  const std::vector<LandmarkObservation> observed = ObserveLandmarks(landmarks, camera, pose, view);
  ASSERT_GT(observed.size(), 30u);
  std::set<int> observed_ids;
  for (const LandmarkObservation& observation : observed) {
    const TruthLandmark& landmark = landmarks[static_cast<size_t>(observation.landmark)];
    const Eigen::Vector3d in_cam = pose * landmark.position;
    EXPECT_LT((camera.Project(in_cam) - observation.pixel).norm(), 1e-9);
    EXPECT_TRUE(IsPointVisible(city.scene, camera, pose, landmark.position, 0.01 * in_cam.z()));
    EXPECT_EQ(city.scene.quads[static_cast<size_t>(landmark.quad)].kind, SurfaceKind::kFacade);
    observed_ids.insert(observation.landmark);
  }
  int visible = 0, missed = 0;
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const double z = (pose * landmarks[i].position).z();
    if (!IsPointVisible(city.scene, camera, pose, landmarks[i].position, 0.01 * std::abs(z))) {
      continue;
    }
    ++visible;
    missed += observed_ids.count(static_cast<int>(i)) == 0 ? 1 : 0;
  }
  EXPECT_LE(missed, visible / 20) << visible << " visible";
}

class SimulateTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new testing::TempDir();
    summary_ = new SimulationSummary(Simulate(Tiny(), folder_->File("run")));
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete folder_;
  }
  static std::string Path(const std::string& relative) { return folder_->File("run/" + relative); }

  static testing::TempDir* folder_;
  static SimulationSummary* summary_;
};

testing::TempDir* SimulateTest::folder_ = nullptr;
SimulationSummary* SimulateTest::summary_ = nullptr;

TEST_F(SimulateTest, FramesVideoIntrinsicsAndTruthPosesAgree) {
  const SimulationOptions options = Tiny();
  EXPECT_EQ(summary_->frames, options.video.frames);
  const Camera camera = ReadIntrinsics(Path("camera.yml"));
  EXPECT_EQ(camera.width, 320);
  EXPECT_EQ(camera.height, 240);
  EXPECT_NEAR(camera.fx, 0.5 * 320 / std::tan(32.0 * M_PI / 180.0), 1e-9);
  EXPECT_EQ(camera.distortion, options.video.camera.distortion);

  const Map truth = ReadColmapText(Path("truth/frames"));
  ASSERT_EQ(truth.key_frames.size(), 16u);
  ASSERT_EQ(truth.cameras.size(), 1u);
  EXPECT_NEAR(truth.cameras[0].camera.cx, camera.cx, 1e-9);  // both in OpenCV's convention
  for (const KeyFrame& frame : truth.key_frames) {
    const cv::Mat image = cv::imread(Path("frames/" + frame.name));
    ASSERT_FALSE(image.empty()) << frame.name;
    EXPECT_EQ(image.cols, 320);
    // Camera height above the (z = 0) ground.
    EXPECT_NEAR(CameraCenterInWorld(frame.cam_from_map).z(), options.video.camera_height_m, 1e-9);
  }
  cv::VideoCapture video(Path("video.mp4"), cv::CAP_FFMPEG);
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  for (cv::Mat image; video.read(image);) ++frames;
  EXPECT_EQ(frames, 16);

  // Landmarks seen twice or more, each observation at its exact projection.
  ASSERT_EQ(static_cast<int>(truth.landmarks.size()), summary_->landmarks);
  EXPECT_GT(truth.landmarks.size(), 100u);
  double worst_px = 0.0;
  for (const Landmark& landmark : truth.landmarks) {
    EXPECT_GE(landmark.observations.size(), 2u);
    for (const Observation& observation : landmark.observations) {
      const KeyFrame& frame = *truth.FindKeyFrame(observation.frame_id);
      const Keypoint& keypoint = frame.keypoints[observation.keypoint_index];
      const Eigen::Vector2d projected =
          truth.cameras[0].camera.Project(frame.cam_from_map * landmark.position_in_map);
      worst_px = std::max(worst_px, (projected - Eigen::Vector2d(keypoint.x, keypoint.y)).norm());
    }
  }
  EXPECT_LT(worst_px, 1e-3);  // float keypoints of COLMAP's text (6 significant digits kept)
}

TEST_F(SimulateTest, GeotagsAreTheTruePositionsPlusGpsNoise) {
  // 1 Hz fixes on a walk of about 57 s at 1.4 m/s, correlated over 10 s: too
  // few independent errors for statistics (GpsErrorsTest checks those), so
  // each error is bounded: 5 sigma of the 3 m per-axis error is 21 m.
  const GeotagTable geotags = ReadGeotagsFile(Path("geotags.csv"));
  EXPECT_EQ(geotags.key, GeotagKey::kFrame);
  ASSERT_EQ(static_cast<int>(geotags.records.size()), summary_->geotags);
  ASSERT_GE(geotags.records.size(), 5u);
  const Map truth = ReadColmapText(Path("truth/frames"));
  const EnuFrame enu(Tiny().scene.origin);
  double sum2 = 0.0;
  for (const GeotagRecord& tag : geotags.records) {
    ASSERT_TRUE(tag.accuracy_m.has_value());
    EXPECT_EQ(*tag.accuracy_m, 3.0);
    ASSERT_LT(tag.frame, 16);
    const Eigen::Vector3d truth_centre =
        CameraCenterInWorld(truth.key_frames[static_cast<size_t>(tag.frame)].cam_from_map);
    const Eigen::Vector3d error = enu.ToEnu(tag.position) - truth_centre;
    EXPECT_LT(error.head<2>().norm(), 21.0);
    EXPECT_GT(error.head<2>().norm(), 0.0);
    sum2 += error.head<2>().squaredNorm();
  }
  EXPECT_GT(sum2, 0.0);
}

TEST_F(SimulateTest, ShotsReportsCellsAndTruthLinkUp) {
  const SimulationOptions options = Tiny();
  const std::vector<ShotRecord> shots = ReadShotsFile(Path("shots.csv"));
  const std::vector<Report> reports = ReadReportsFile(Path("reports.csv"));
  const std::vector<CellRecord> cells = ReadCellsFile(Path("cells.csv"));
  const std::vector<TruthRecord> truth = ReadTruthFile(Path("truth/truth.csv"));
  const std::vector<OcclusionRecord> occlusion = ReadOcclusionFile(Path("truth/occlusion.csv"));
  const Map shot_truth = ReadColmapText(Path("truth/shots"));
  ASSERT_EQ(static_cast<int>(shots.size()), options.shots.count + options.shots.per_track);
  EXPECT_EQ(static_cast<int>(cells.size()), options.radio.num_cells);
  EXPECT_EQ(static_cast<int>(reports.size()), options.shots.count + options.tracks.reports);
  ASSERT_EQ(truth.size(), reports.size());
  ASSERT_EQ(occlusion.size(), shots.size());
  ASSERT_EQ(shot_truth.key_frames.size(), shots.size());
  // The model the reports were drawn with, as a radio model file.
  const RadioModelSpec model = ReadRadioModelFile(Path("truth/radio-model.json"));
  EXPECT_EQ(model.kind, PropagationKind::kLogDistance);
  EXPECT_EQ(model.log_distance.shadowing_sigma_db, options.radio.shadowing_sigma_db);
  EXPECT_EQ(model.shadowing_correlation, options.radio.shadowing_correlation);

  const std::set<std::string> cell_ids = [&] {
    std::set<std::string> ids;
    for (const CellRecord& cell : cells) ids.insert(cell.cell_id);
    return ids;
  }();
  std::map<std::string, const TruthRecord*> truth_by_id;
  for (const TruthRecord& record : truth) truth_by_id[record.report_id] = &record;
  for (const Report& report : reports) {
    ASSERT_EQ(truth_by_id.count(report.report_id), 1u) << report.report_id;
    EXPECT_LE(report.cells.size(), 7u);
    for (const CellMeasurement& cell : report.cells) {
      EXPECT_EQ(cell_ids.count(cell.cell_id), 1u) << cell.cell_id;
      EXPECT_GE(cell.rss_dbm, options.radio.sensitivity_dbm);
      EXPECT_LE(cell.rss_dbm, options.radio.saturation_dbm);
    }
    EXPECT_EQ(report.track_id, truth_by_id[report.report_id]->track_id);
  }

  // Each shot: its report, its true pose (camera centre over the truth
  // position, at phone height), its image at the camera's size.
  const EnuFrame enu(options.scene.origin);
  int occluded = 0;
  for (size_t i = 0; i < shots.size(); ++i) {
    ASSERT_TRUE(shots[i].report_id.has_value());
    ASSERT_EQ(truth_by_id.count(*shots[i].report_id), 1u);
    const KeyFrame& pose = shot_truth.key_frames[i];
    EXPECT_EQ(pose.name, shots[i].image);
    EXPECT_EQ(occlusion[i].image, shots[i].image);
    const Eigen::Vector3d centre = CameraCenterInWorld(pose.cam_from_map);
    const Eigen::Vector3d position = enu.ToEnu(truth_by_id[*shots[i].report_id]->position);
    EXPECT_LT((centre.head<2>() - position.head<2>()).norm(), 1e-3);  // 1e-9 degree rounding
    EXPECT_GE(centre.z(), options.shots.height_min_m);
    EXPECT_LE(centre.z(), options.shots.height_max_m);
    const cv::Mat image = cv::imread(shots[i].image_path);
    ASSERT_FALSE(image.empty()) << shots[i].image_path;
    EXPECT_EQ(image.cols, 320);
    const Camera& camera = shot_truth.FindCamera(pose.camera_id)->camera;
    // The phone's EXIF gives the shot's own (zoomed) focal length: f_mm is
    // rounded to 1 um of 1.4 um pixels, under 0.1% here.
    const std::optional<Camera> from_exif = CameraFromExif(ReadExif(shots[i].image_path));
    ASSERT_TRUE(from_exif.has_value()) << shots[i].image_path;
    EXPECT_NEAR(from_exif->fx, camera.fx, 1e-3 * camera.fx);
    EXPECT_GE(camera.fx, MakeCamera(options.shots.camera).fx - 1e-9);  // zoomed in, never out
    EXPECT_LE(camera.fx, options.shots.zoom_max * MakeCamera(options.shots.camera).fx + 1e-9);
    if (occlusion[i].occluded_fraction > 0.0) ++occluded;
  }
  EXPECT_EQ(occluded, summary_->occluded_shots);
  EXPECT_EQ(occluded, options.shots.occluded);
  EXPECT_EQ(ReadIntrinsics(Path("shots/camera.yml")).width, 320);
}

TEST_F(SimulateTest, SameSeedSameBytesOtherSeedOtherScenario) {
  const std::map<std::string, std::string> first = ReadTree(Path(""));
  testing::TempDir other;
  Simulate(Tiny(), other.File("again"));
  const std::map<std::string, std::string> again = ReadTree(other.File("again"));
  ASSERT_EQ(first.size(), again.size());
  for (const auto& [name, contents] : first) {
    ASSERT_EQ(again.count(name), 1u) << name;
    EXPECT_TRUE(again.at(name) == contents) << name << " differs between runs with one seed";
  }
  // One thread renders the same bytes as all of them.
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  Simulate(Tiny(), other.File("one-thread"));
  cv::setNumThreads(threads);
  EXPECT_TRUE(ReadTree(other.File("one-thread")) == first) << "differs on one thread";
  SimulationOptions options = Tiny();
  options.seed = 2;
  Simulate(options, other.File("seed2"));
  EXPECT_NE(ReadFileToString(other.File("seed2/cells.csv")), first.at("cells.csv"));
  EXPECT_NE(ReadFileToString(other.File("seed2/frames/frame_00003.jpg")),
            first.at("frames/frame_00003.jpg"));
}

TEST(SimulateRunTest, NeverOverwritesOrLeavesHalfAScenario) {
  testing::TempDir temp;
  const std::string folder = temp.File("scenario");
  fs::create_directories(folder);
  testing::WriteTextFile(folder + "/keep.txt", "mine");
  EXPECT_THROW(Simulate(Tiny(), folder), IoError);
  SimulationOptions bad = Tiny();
  bad.video.frames = 0;
  EXPECT_THROW(Simulate(bad, folder, {true}), ConfigError);
  EXPECT_EQ(ReadFileToString(folder + "/keep.txt"), "mine");
  // Nothing else beside it: no staging folder left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(temp.path()), fs::directory_iterator()), 1);
  // With overwrite, the old folder is replaced whole.
  SimulationOptions small = Tiny();
  small.video.frames = 4;
  small.shots.count = 2;
  small.shots.occluded = 0;
  small.tracks.count = 0;
  Simulate(small, folder, {true});
  EXPECT_FALSE(fs::exists(folder + "/keep.txt"));
  EXPECT_TRUE(fs::exists(folder + "/scenario.json"));
  EXPECT_EQ(std::distance(fs::directory_iterator(temp.path()), fs::directory_iterator()), 1);
  // The scenario file it wrote reproduces its options.
  SimulationOptions read_back = PresetOptions("city");
  ApplyScenarioJson(ReadFileToString(folder + "/scenario.json"), "scenario.json", read_back);
  EXPECT_EQ(OptionsToJson(read_back), OptionsToJson(small));
}

TEST(SimulateCommandTest, ExitCodesAndMessages) {
  testing::TempDir temp;
  EXPECT_EQ(testing::RunProjectCommand("simulate", "--help").exit_code, 0);
  const testing::CommandResult no_folder = testing::RunProjectCommand("simulate", "");
  EXPECT_EQ(no_folder.exit_code, 2) << no_folder.err;
  const testing::CommandResult bad_field =
      testing::RunProjectCommand("simulate", temp.File("x") + " --set video.frame=3");
  EXPECT_EQ(bad_field.exit_code, 5) << bad_field.err;
  EXPECT_NE(bad_field.err.find("video.frame"), std::string::npos) << bad_field.err;
  const testing::CommandResult printed =
      testing::RunProjectCommand("simulate", "--preset city --print-options");
  EXPECT_EQ(printed.exit_code, 0);
  EXPECT_NE(printed.out.find("\"layout\": \"grid\""), std::string::npos);
  testing::WriteTextFile(temp.File("scenario.json"), "{\"video\": {\"frames\": -2}}");
  const testing::CommandResult bad_value = testing::RunProjectCommand(
      "simulate", temp.File("y") + " --scenario " + temp.File("scenario.json"));
  EXPECT_EQ(bad_value.exit_code, 5) << bad_value.err;
  EXPECT_FALSE(fs::exists(temp.File("y")));
}

}  // namespace
}  // namespace bimodal
