// localizer: places a phone from its measurement reports and/or a photo, in a
// map. `inspect` validates inputs; `vision` places shots by their photo alone;
// `radio` places reports by their signal strengths alone; `calibrate` and
// `fingerprint` learn radio models from drive tests; `locate` fuses both
// (locate_command.cc).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "localizer/command_options.h"
#include "localizer/debug_image.h"
#include "localizer/fingerprint_estimators.h"
#include "localizer/inputs.h"
#include "localizer/locate_command.h"
#include "localizer/radio_calibrate.h"
#include "localizer/radio_localize.h"
#include "localizer/shot.h"
#include "localizer/vision.h"
#include "shared/map/map_file.h"
#include "shared/tables/reports.h"
#include "shared/tables/shots.h"
#include "shared/tables/truth.h"
#include "shared/util/cli.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/log.h"
#include "shared/util/progress.h"
#include "shared/util/timer.h"

namespace bimodal {
namespace {

struct VisionCommand {
  std::string map_path;
  std::string image;
  std::string shots_path;
  std::string intrinsics_path;
  std::string output;
  std::string debug_image;
  std::string frames_folder;
  std::vector<double> search_center;
  double search_radius = 0.0;
  VisionOptions options;
  int64_t max_image_pixels = kDefaultMaxImagePixels;
};

void AddVisionCommand(CLI::App& app, VisionCommand& c) {
  CLI::App* vision = app.add_subcommand(
      "vision",
      "Place shots in a map by their photo alone: retrieval, 2D-3D matching, P3P RANSAC, "
      "refinement. One JSON result per shot (JSON Lines for a shots CSV); a shot that cannot "
      "be placed is a result with status \"rejected\" and the reason, not an error. The map is "
      "never changed.");
  vision->add_option("image", c.image, "The shot (JPEG, PNG)");
  vision->add_option("--map", c.map_path, "Map file (from mapper)")->required();
  vision->add_option("--shots", c.shots_path, "Shots CSV: image [, report_id, track_id, time_s]");
  vision->add_option("--intrinsics", c.intrinsics_path,
                     "The shots' intrinsics (OpenCV YAML/JSON); default: EXIF, else the map's "
                     "camera when the aspect ratio agrees, else a 60-degree field of view; "
                     "all but these refined with the pose (k1, and the focal length unless "
                     "from EXIF)");
  vision->add_option("-o,--output", c.output, "Result file (written atomically); default stdout");
  AddMaxImagePixelsOption(*vision, c.max_image_pixels);
  vision
      ->add_option("--max-image-size", c.options.max_image_size,
                   "Longest side the shot's features are detected at (0: full size)")
      ->capture_default_str();
  vision
      ->add_option("--search-center", c.search_center,
                   "Restrict retrieval to key frames near x,y (map frame, ENU metres)")
      ->expected(2)
      ->delimiter(',');
  vision->add_option("--search-radius", c.search_radius, "Radius of the search area (metres)");
  vision->add_option("--places", c.options.max_places, "Candidate places tried")
      ->capture_default_str();
  vision->add_option("--min-inliers", c.options.min_inliers, "Fewer inliers reject the fix")
      ->capture_default_str();
  vision
      ->add_option("--max-error", c.options.pose.ransac.max_error,
                   "RANSAC inlier threshold, pixels at the detection size")
      ->capture_default_str();
  vision->add_flag("!--map-registration-rms", c.options.key_frame_registration_errors,
                   "Add the map's one registration_rms to every pose's covariance, not the "
                   "registration errors of the key frames that see it (for comparison; a map "
                   "of format 1.0 has only the one)");
  vision->add_option("--seed", c.options.seed, "RANSAC seed")->capture_default_str();
  vision->add_option("--debug-image", c.debug_image,
                     "PNG of the shot beside the best key frame with the inlier matches (one "
                     "shot only)");
  vision->add_option("--frames", c.frames_folder,
                     "Folder of the map's key-frame images, for --debug-image");
}

int RunVision(const VisionCommand& c) {
  CheckMaxImagePixels(c.max_image_pixels);
  if (c.image.empty() == c.shots_path.empty()) {
    throw UsageError("vision: give one shot image or --shots CSV, not both");
  }
  if (!c.debug_image.empty() && !c.shots_path.empty()) {
    throw UsageError("vision: --debug-image needs a single shot");
  }
  if (c.search_center.empty() != (c.search_radius == 0.0)) {
    throw UsageError("vision: --search-center and --search-radius go together");
  }
  VisionOptions options = c.options;
  if (!c.search_center.empty()) {
    options.retrieval.search_area =
        SearchArea{{c.search_center[0], c.search_center[1]}, c.search_radius};
  }
  options.Check();
  if (!c.output.empty()) CheckOutputFolder(c.output);
  if (!c.debug_image.empty()) CheckOutputFolder(c.debug_image);
  std::vector<ShotRecord> records;
  if (!c.shots_path.empty()) {
    records = ReadShotsFile(c.shots_path);
  } else {
    ShotRecord record;
    record.image = c.image;
    record.image_path = c.image;
    records.push_back(record);
  }
  const Map map = ReadMap(c.map_path);
  if (!map.origin) LogWarning() << c.map_path << ": not geo-registered; positions in its own frame";
  const VisionLocalizer localizer(map, options, c.map_path);
  std::ostringstream out;
  Progress progress("shots placed", records.size());
  size_t accepted = 0;
  for (const ShotRecord& record : records) {
    const Shot shot =
        LoadShotOfRecord(record, c.shots_path, c.intrinsics_path, map, c.max_image_pixels);
    const VisionResult result = localizer.Localize(shot);
    if (result.accepted) ++accepted;
    const nlohmann::json json =
        VisionResultJson(map, shot, result, c.shots_path.empty() ? nullptr : &record);
    out << DumpResultJson(json, c.shots_path.empty()) << "\n";
    if (!c.debug_image.empty()) {
      WritePng(c.debug_image, DrawVisionDebug(map, shot, result, c.frames_folder));
    }
    progress.Advance();
  }
  if (c.output.empty()) {
    std::cout << out.str();
  } else {
    WriteFileAtomically(c.output, out.str());
  }
  LogInfo() << accepted << " of " << records.size() << " shots placed by vision";
  return static_cast<int>(kExitSuccess);
}

struct RadioCommand {
  LocalizerInputOptions inputs;
  std::string duplicate_cells = "first";
  std::string model_path;
  std::string fingerprint_path;
  std::vector<std::string> methods = {"ml"};
  std::string output;
  RadioEstimatorOptions options;
};

void AddRadioCommand(CLI::App& app, RadioCommand& c) {
  CLI::App* radio = app.add_subcommand(
      "radio",
      "Place measurement reports by their signal strengths alone, with a propagation model "
      "and a cells table: one JSON result per report (JSON Lines for a reports CSV). A report "
      "that hears one or two known cells gets a coarse answer (status \"coarse\", the reason "
      "and an honest radius); one with no known cell gets status \"failed\". Neither is an "
      "error.");
  radio
      ->add_option("--cells", c.inputs.cells_path, "Cells CSV: cell_id, lat, lon [, height_m, ...]")
      ->required();
  radio->add_option("--reports", c.inputs.reports_path,
                    "Measurement reports CSV: report_id, cell_id, rss_dbm [, time_s, track_id]");
  radio->add_option("--request", c.inputs.request_path,
                    "One geolocation-API JSON request (radioType, cellTowers)");
  radio->add_option("--model", c.model_path,
                    "Radio model file (JSON: model, parameters, shadowing_correlation, cells); "
                    "default: the fingerprint's, else log-distance, P0 15 dBm at 1 m, n 3.5, "
                    "sigma 6 dB, rho 0");
  radio->add_option("--fingerprint", c.fingerprint_path,
                    "Radio fingerprint file (from 'localizer fingerprint'), for the methods "
                    "fingerprint and knn");
  radio
      ->add_option("--methods", c.methods,
                   "Estimators, the first one's fix at the top level, all under \"estimates\": "
                   "ml (maximum likelihood), wnls (weighted least squares on ranges), circles "
                   "(the paper's Apollonius circles), strongest (strongest cell), centroid "
                   "(RSS-weighted centroid), fingerprint (maximum likelihood on the "
                   "fingerprint), knn (nearest-neighbour fingerprinting), or all (the "
                   "fingerprint methods only with --fingerprint)")
      ->delimiter(',')
      ->capture_default_str();
  radio
      ->add_option("--circles", c.options.max_circles,
                   "Pairs of cells (circles) used by 'circles', strongest first; 0: all")
      ->capture_default_str();
  radio
      ->add_option("--coverage", c.options.coverage,
                   "Share of reports whose error the accuracy radius should bound")
      ->capture_default_str();
  radio
      ->add_option("--max-range", c.options.max_range_m,
                   "Farthest a phone can be from a cell it hears (m): bounds the search area")
      ->capture_default_str();
  AddOccupancyOption(*radio, c.options.occupancy_flat_share);
  AddDuplicateCellsOption(*radio, c.duplicate_cells);
  radio->add_option(
      "-o,--output", c.output,
      "Result file (written atomically); default stdout, each result as it is made (a failed run "
      "leaves the results before the failure there, and exits non-zero)");
}

std::vector<RadioMethod> ParseMethods(const std::vector<std::string>& names,
                                      bool have_fingerprint) {
  std::vector<RadioMethod> methods;
  for (const std::string& name : names) {
    if (name == "all") {
      std::vector<RadioMethod> all = {RadioMethod::kMaximumLikelihood, RadioMethod::kLeastSquares,
                                      RadioMethod::kCircles, RadioMethod::kStrongestCell,
                                      RadioMethod::kCentroid};
      if (have_fingerprint) {
        all.insert(all.begin(), RadioMethod::kFingerprint);
        all.push_back(RadioMethod::kNearestNeighbours);
      }
      for (RadioMethod method : all) {
        if (std::find(methods.begin(), methods.end(), method) == methods.end()) {
          methods.push_back(method);
        }
      }
      continue;
    }
    const std::optional<RadioMethod> method = ParseRadioMethod(name);
    if (!method) {
      throw UsageError("radio: unknown method '" + name +
                       "' (ml, wnls, circles, strongest, centroid, fingerprint, knn, all)");
    }
    if (IsFingerprintMethod(*method) && !have_fingerprint) {
      throw UsageError("radio: method '" + name + "' needs --fingerprint");
    }
    if (std::find(methods.begin(), methods.end(), *method) == methods.end()) {
      methods.push_back(*method);
    }
  }
  if (methods.empty()) throw UsageError("radio: --methods names no method");
  return methods;
}

int RunRadio(RadioCommand& c) {
  if (c.inputs.reports_path.empty() == c.inputs.request_path.empty()) {
    throw UsageError("radio: give one of --reports CSV or --request JSON, not both");
  }
  const std::vector<RadioMethod> methods = ParseMethods(c.methods, !c.fingerprint_path.empty());
  c.options.Check();
  if (!c.output.empty()) CheckOutputFolder(c.output);
  c.inputs.reports.duplicate_cells = ParseDuplicateCells(c.duplicate_cells);
  // A report file is streamed (ReportFileStream): its values are checked
  // here, its reports handed on one by one as they are placed.
  LocalizerInputOptions input_options = c.inputs;
  input_options.reports_path.clear();
  const LocalizerInputs inputs = LoadLocalizerInputs(input_options);
  std::optional<ReportFileStream> stream;
  if (!c.inputs.reports_path.empty()) stream.emplace(c.inputs.reports_path, c.inputs.reports);
  const size_t num_reports = stream ? stream->num_reports() : inputs.reports.size();
  std::shared_ptr<FingerprintModel> fingerprint;
  if (!c.fingerprint_path.empty()) {
    fingerprint = std::make_shared<FingerprintModel>(FingerprintModel::Read(c.fingerprint_path));
  }
  RadioModelSpec spec;
  if (!c.model_path.empty()) {
    spec = ReadRadioModelFile(c.model_path);
  } else if (fingerprint) {
    spec = fingerprint->model_spec();
  } else {
    LogInfo() << "radio: no --model; the default log-distance model";
  }
  std::optional<Geodetic> origin;
  if (fingerprint) origin = fingerprint->frame_origin();
  const RadioSetup setup(inputs.cells, spec, c.inputs.cells_path, origin);
  if (fingerprint) {
    fingerprint->Bind(setup);
    if (std::abs(fingerprint->meta().coverage - c.options.coverage) > 1e-9) {
      LogWarning() << "radio: the fingerprint's radii were calibrated for coverage "
                   << fingerprint->meta().coverage << ", not " << c.options.coverage
                   << ": knn's radius keeps its calibration";
    }
  }
  std::vector<std::unique_ptr<RadioEstimator>> estimators;
  for (RadioMethod method : methods) {
    estimators.push_back(MakeAnyRadioEstimator(method, c.options, fingerprint));
  }
  // Each result is written as it is made (a million-row report file gives
  // some 100 MB of JSON Lines): to stdout, or to a temporary file renamed
  // onto --output at the end, so a failed run keeps an existing output.
  size_t placed = 0;
  const auto place_all = [&](std::ostream& out) {
    Progress progress("reports placed", num_reports);
    const auto place = [&](const Report& report) {
      const RadioObservation observation = setup.Observe(report);
      std::vector<RadioFix> fixes;
      for (const auto& estimator : estimators) {
        fixes.push_back(estimator->Estimate(observation, setup.context()));
      }
      if (fixes.front().status != RadioStatus::kFailed) ++placed;
      const nlohmann::ordered_json json =
          RadioResultJson(report, observation, fixes, setup.frame());
      out << DumpResultJson(json, !c.inputs.request_path.empty()) << "\n";
      progress.Advance();
    };
    if (stream) {
      stream->ForEach(place);
    } else {
      for (const Report& report : inputs.reports) place(report);
    }
  };
  if (c.output.empty()) {
    place_all(std::cout);
  } else {
    WriteStreamAtomically(c.output, place_all);
  }
  LogInfo() << placed << " of " << num_reports << " reports placed by "
            << RadioMethodName(methods.front());
  return static_cast<int>(kExitSuccess);
}

// What calibrate and fingerprint share: drive-test inputs.
struct DriveTestInputs {
  LocalizerInputOptions inputs;
  std::string duplicate_cells = "first";
  std::string truth_path;
  std::string output;
};

void AddDriveTestOptions(CLI::App& command, DriveTestInputs& c) {
  command.add_option("--cells", c.inputs.cells_path, "Cells CSV")->required();
  command.add_option("--reports", c.inputs.reports_path, "Measurement reports CSV")->required();
  command.add_option("--truth", c.truth_path, "Truth CSV: report_id, lat, lon")->required();
  AddDuplicateCellsOption(command, c.duplicate_cells);
}

struct CalibrateCommand : DriveTestInputs {
  std::string fit = "censored";
  bool pooled = false;
  CalibrationOptions options;
};

void AddCalibrateCommand(CLI::App& app, CalibrateCommand& c) {
  CLI::App* calibrate = app.add_subcommand(
      "calibrate",
      "Fit a log-distance radio model file from reports with truth (drive tests). 'censored' "
      "(default): maximum likelihood with outliers, saturated powers as 'at least' and cells "
      "not heard as 'below what the report could list', a P0 and exponent per cell about "
      "pooled ones; 'heard': the same on the heard powers alone; 'ols': pooled least squares "
      "(the crude baseline). The fit's figures go to stderr.");
  AddDriveTestOptions(*calibrate, c);
  calibrate->add_option("--fit", c.fit, "censored, heard or ols")
      ->check(CLI::IsMember({"censored", "heard", "ols"}))
      ->capture_default_str();
  calibrate->add_flag("--pooled", c.pooled, "One P0 and exponent for all cells (not per cell)");
  calibrate
      ->add_option("--ref-power-prior", c.options.ref_power_prior_db,
                   "1-sigma of a cell's P0 about the pooled P0 (dB)")
      ->capture_default_str();
  calibrate
      ->add_option("--exponent-prior", c.options.exponent_prior,
                   "1-sigma of a cell's exponent about the pooled one")
      ->capture_default_str();
  calibrate->add_option("-o,--output", c.output, "Radio model file (JSON, written atomically)")
      ->required();
}

struct DriveTestData {
  LocalizerInputs inputs;
  std::vector<TruthRecord> truth;
};

DriveTestData LoadDriveTest(DriveTestInputs& c) {
  CheckOutputFolder(c.output);
  c.inputs.reports.duplicate_cells = ParseDuplicateCells(c.duplicate_cells);
  DriveTestData data;
  data.inputs = LoadLocalizerInputs(c.inputs);
  data.truth = ReadTruthFile(c.truth_path);
  return data;
}

int RunCalibrate(CalibrateCommand& c) {
  c.options.censoring = c.fit == "censored";
  c.options.per_cell = !c.pooled;
  c.options.Check();
  const DriveTestData data = LoadDriveTest(c);
  const RadioSetup setup(data.inputs.cells, RadioModelSpec(), c.inputs.cells_path);
  RadioModelSpec spec;
  if (c.fit == "ols") {
    PooledFitStats stats;
    spec =
        FitLogDistancePooled(setup, data.inputs.reports, data.truth, c.inputs.reports_path, &stats);
    LogInfo() << "fitted " << stats.links << " links of " << stats.reports << " reports ("
              << stats.reports_without_truth << " reports without truth, " << stats.unknown_cells
              << " measurements of unknown cells)";
  } else {
    const TrainingSet training =
        MakeTrainingSet(setup, data.inputs.reports, data.truth, c.inputs.reports_path);
    CalibrationFit fit;
    spec = FitLogDistance(setup, training, c.options, c.inputs.reports_path, &fit);
    LogInfo() << "fitted " << fit.heard_links << " heard links (" << fit.saturated_links
              << " saturated) and " << fit.unheard_links << " unheard links of "
              << training.reports.size() << " reports, " << fit.cells_fitted
              << " cells with their own P0 and exponent, in " << fit.iterations << " iterations, "
              << fit.seconds << " s";
  }
  LogInfo() << "pooled P0 " << spec.log_distance.ref_power_dbm << " dBm at 1 m, n "
            << spec.log_distance.path_loss_exponent << ", sigma "
            << spec.log_distance.shadowing_sigma_db << " dB, rho " << spec.shadowing_correlation;
  WriteFileAtomically(c.output, RadioModelJson(spec));
  return static_cast<int>(kExitSuccess);
}

struct FingerprintCommand : DriveTestInputs {
  std::string model_path;
  FingerprintTrainingOptions options;
};

void AddFingerprintCommand(CLI::App& app, FingerprintCommand& c) {
  CLI::App* command = app.add_subcommand(
      "fingerprint",
      "Learn a radio fingerprint file from reports with truth (drive tests): per cell and "
      "grid node the mean and spread of its power and the probability it is listed, by "
      "kernel regression towards a radio model, tempered and with radii calibrated on "
      "held-out tracks; for 'radio --fingerprint'. Without --model the model is first "
      "calibrated from the same reports (calibrate's 'censored' fit).");
  AddDriveTestOptions(*command, c);
  command->add_option("--model", c.model_path,
                      "Radio model file: the prior and fallback (default: calibrated here)");
  FingerprintOptions& f = c.options.fingerprint;
  command->add_option("--step", f.step_m, "Grid spacing (m)")->capture_default_str();
  command->add_option("--bandwidth", f.bandwidth_m, "Kernel 1-sigma (m)")->capture_default_str();
  command->add_option("--margin", f.margin_m, "Grid beyond the training positions (m)")
      ->capture_default_str();
  command
      ->add_option("--prior-weight", f.prior_weight,
                   "The model's weight at a node, in training reports")
      ->capture_default_str();
  command->add_option("--neighbours", f.neighbours, "k of nearest-neighbour matching")
      ->capture_default_str();
  command
      ->add_option("--coverage", c.options.estimator.coverage,
                   "Share of reports whose error the radii should bound")
      ->capture_default_str();
  AddOccupancyOption(*command, c.options.estimator.occupancy_flat_share);
  command->add_option("-o,--output", c.output, "Fingerprint file (written atomically)")->required();
}

int RunFingerprint(FingerprintCommand& c) {
  c.options.Check();
  const DriveTestData data = LoadDriveTest(c);
  RadioModelSpec spec;
  if (!c.model_path.empty()) {
    spec = ReadRadioModelFile(c.model_path);
  } else {
    const RadioSetup raw(data.inputs.cells, RadioModelSpec(), c.inputs.cells_path);
    CalibrationFit fit;
    spec = FitLogDistance(
        raw, MakeTrainingSet(raw, data.inputs.reports, data.truth, c.inputs.reports_path),
        CalibrationOptions(), c.inputs.reports_path, &fit);
    LogInfo() << "calibrated the model: pooled n " << fit.path_loss_exponent << ", sigma "
              << fit.shadowing_sigma_db << " dB, in " << fit.seconds << " s";
  }
  const RadioSetup setup(data.inputs.cells, spec, c.inputs.cells_path);
  const TrainingSet training =
      MakeTrainingSet(setup, data.inputs.reports, data.truth, c.inputs.reports_path);
  const Timer timer;
  FingerprintModel model = TrainFingerprint(setup, training, c.options);
  model.mutable_meta().source = c.inputs.reports_path;
  const std::string bytes = model.Serialize();
  WriteFileAtomically(c.output, bytes);
  LogInfo() << "fingerprint of " << model.meta().training_reports << " reports ("
            << model.meta().training_tracks << " tracks): " << model.num_nodes() << " nodes, "
            << model.num_entries() << " cell entries, " << bytes.size() << " bytes, temperature "
            << model.meta().temperature << ", knn radius " << model.meta().neighbour_radius_m
            << " m (" << model.meta().validation_reports << " held-out reports), trained in "
            << timer.ElapsedSeconds() << " s";
  return static_cast<int>(kExitSuccess);
}

int Main(int argc, char** argv) {
  CLI::App app{
      "localizer: finds where a phone user stands from the signal strengths the phone "
      "reports and a photo matched against a map.",
      "localizer"};
  app.require_subcommand(1);
  CommonFlags flags;
  AddCommonFlags(app, "localizer", flags);

  LocalizerInputOptions options;
  std::string duplicate_cells = "first";
  CLI::App* inspect =
      app.add_subcommand("inspect", "Read and cross-check inputs; print a JSON summary on stdout");
  inspect->add_option("--map", options.map_path, "Map file (from mapper)");
  inspect->add_option("--cells", options.cells_path,
                      "Cells CSV: cell_id, lat, lon [, height_m, ref_power_dbm, ...]");
  inspect->add_option("--reports", options.reports_path,
                      "Measurement reports CSV: report_id, cell_id, rss_dbm [, time_s, track_id]");
  inspect->add_option("--request", options.request_path,
                      "One geolocation-API JSON request (radioType, cellTowers)");
  inspect->add_option("--shots", options.shots_path, "Shots CSV: image [, report_id, ...]");
  AddDuplicateCellsOption(*inspect, duplicate_cells);

  VisionCommand vision;
  AddVisionCommand(app, vision);
  RadioCommand radio;
  AddRadioCommand(app, radio);
  CalibrateCommand calibrate;
  AddCalibrateCommand(app, calibrate);
  FingerprintCommand fingerprint;
  AddFingerprintCommand(app, fingerprint);
  LocateCommand locate;
  AddLocateCommand(app, locate);

  if (const auto done = ParseCommandLine(app, argc, argv)) return *done;
  return RunCommand("localizer", [&]() {
    flags.Apply();
    if (app.got_subcommand("vision")) return RunVision(vision);
    if (app.got_subcommand("radio")) return RunRadio(radio);
    if (app.got_subcommand("calibrate")) return RunCalibrate(calibrate);
    if (app.got_subcommand("fingerprint")) return RunFingerprint(fingerprint);
    if (app.got_subcommand("locate")) return RunLocate(locate);
    options.reports.duplicate_cells = ParseDuplicateCells(duplicate_cells);
    if (options.map_path.empty() && options.cells_path.empty() && options.reports_path.empty() &&
        options.request_path.empty() && options.shots_path.empty()) {
      throw UsageError(
          "inspect: give at least one of --map, --cells, --reports, --request, --shots");
    }
    std::cout << InputsSummaryJson(LoadLocalizerInputs(options)) << "\n";
    return static_cast<int>(kExitSuccess);
  });
}

}  // namespace
}  // namespace bimodal

int main(int argc, char** argv) { return bimodal::Main(argc, argv); }
