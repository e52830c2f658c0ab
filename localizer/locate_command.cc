#include "localizer/locate_command.h"

#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "localizer/command_options.h"
#include "localizer/debug_image.h"
#include "localizer/fingerprint_estimators.h"
#include "localizer/locate_drawing.h"
#include "shared/map/map_file.h"
#include "shared/tables/truth.h"
#include "shared/util/cli.h"
#include "shared/util/command.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/log.h"
#include "shared/util/progress.h"

namespace bimodal {

void AddLocateCommand(CLI::App& app, LocateCommand& c) {
  CLI::App* locate = app.add_subcommand(
      "locate",
      "The complete localizer: each measurement report (and the shot sent with it, by "
      "report_id) placed by fusing its radio likelihood with the shot's candidate poses in a "
      "particle filter with hybrid particles; with --track, the reports of each track_id in "
      "time order through one filter with a motion model. One JSON result per report or shot "
      "(JSON Lines; pretty JSON for one --request or one image). A report or shot that cannot "
      "be placed is a result with status \"failed\" and the reason, not an error.");
  locate->add_option("image", c.image, "One shot (JPEG, PNG), alone or with --request");
  locate->add_option("--map", c.inputs.map_path, "Map file (from mapper; geo-registered to fuse)");
  locate->add_option("--cells", c.inputs.cells_path, "Cells CSV: cell_id, lat, lon [, ...]");
  locate->add_option("--reports", c.inputs.reports_path,
                     "Measurement reports CSV: report_id, cell_id, rss_dbm [, track_id, time_s]");
  locate->add_option("--request", c.inputs.request_path,
                     "One geolocation-API JSON request; '-' reads standard input");
  locate->add_option("--shots", c.inputs.shots_path,
                     "Shots CSV: image [, report_id, track_id, time_s]; a shot goes with the "
                     "report of its report_id");
  locate->add_option("--intrinsics", c.intrinsics_path,
                     "The shots' intrinsics (OpenCV YAML/JSON); default: EXIF, else the map's "
                     "camera, else a 60-degree field of view, refined with the pose (k1, and "
                     "the focal length unless from EXIF)");
  AddMaxImagePixelsOption(*locate, c.max_image_pixels);
  locate->add_option("--model", c.model_path,
                     "Radio model file; default: the fingerprint's, else log-distance P0 15 dBm, "
                     "n 3.5, sigma 6 dB");
  locate->add_option("--fingerprint", c.fingerprint_path,
                     "Radio fingerprint (from 'localizer fingerprint'): its likelihood replaces "
                     "the model's");
  locate->add_option("--radio-method", c.radio_method,
                     "The radio fix reported and proposed from (ml, wnls, circles, strongest, "
                     "centroid, fingerprint, knn); default with --fingerprint: fingerprint "
                     "(knn with --track), else ml");
  locate->add_flag("--track", c.options.tracking,
                   "Track each track_id over its reports (time_s) with a constant-velocity "
                   "motion model");
  locate->add_flag("--smooth", c.options.smoothing,
                   "With --track: each estimate from all of its track's reports, later ones "
                   "too (a two-filter smoother: a second filter runs backward in time); the "
                   "forward filter's estimate is kept as the estimate 'filtered'");
  FusionOptions& f = c.options.fusion;
  locate->add_option("--particles", f.particles, "Particles of a fresh cloud; the most kept")
      ->capture_default_str();
  locate->add_option("--min-particles", f.min_particles, "Fewest particles KLD sampling keeps")
      ->capture_default_str();
  locate->add_flag("!--fixed-count", f.adaptive,
                   "Keep --particles throughout (no KLD sampling when tracking)");
  locate
      ->add_option("--threshold", f.correction.error_mean_threshold_m,
                   "Error mean (m: weighted mean distance of the particles to the estimate) "
                   "below which the rest of a report's evidence is applied in one step")
      ->capture_default_str();
  locate->add_option("--max-iterations", f.correction.max_steps, "Progressive-correction steps")
      ->capture_default_str();
  locate
      ->add_option("--vision-prior", f.vision_prior_accepted,
                   "Probability that an accepted shot's best place is right")
      ->capture_default_str();
  locate
      ->add_option("--decision-radius", f.decision_radius_m,
                   "The estimate is the mode (the shot's fix, another place, or the fix "
                   "wrong) with the most of its probability within this many metres of its "
                   "densest point, among the modes holding 5% of the cloud or more, at that "
                   "point; 0: the most probable mode, at its central mean")
      ->capture_default_str();
  locate->add_option("--max-speed", f.max_speed_mps, "Fastest the phone moves when tracking (m/s)")
      ->capture_default_str();
  locate
      ->add_option("--acceleration", f.acceleration_sigma_mps2,
                   "1-sigma acceleration per axis when tracking (m/s^2)")
      ->capture_default_str();
  locate->add_option("--max-gap", f.max_gap_s, "A longer silence restarts a track (s)")
      ->capture_default_str();
  locate
      ->add_option("--track-radio-power", f.track_radio_power,
                   "Power on each report's radio likelihood when tracking (shared shadowing)")
      ->capture_default_str();
  AddOccupancyOption(*locate, c.options.radio.occupancy_flat_share);
  locate->add_flag("--track-occupancy", f.track_occupancy,
                   "Tracking: weigh the occupancy prior too (single shots always do)");
  locate
      ->add_option("--coverage", f.coverage,
                   "Share of results whose error the accuracy radius should bound")
      ->capture_default_str();
  locate
      ->add_option("--search-factor", c.options.vision_search_factor,
                   "Retrieval restricted to this many radio radii (plus 50 m) about the radio "
                   "fix; 0: the whole map")
      ->capture_default_str();
  locate->add_flag("!--map-registration-rms", c.vision.key_frame_registration_errors,
                   "Vision: add the map's registration_rms to every pose's covariance, not the "
                   "registration errors of the key frames that see it (for comparison)");
  locate->add_option("--seed", f.seed, "Seed of the filter and of RANSAC")->capture_default_str();
  locate->add_option("--png", c.png,
                     "PNG of the first result's particle cloud over the map's landmarks, with "
                     "cells, estimate and radius (the paper's figure 7)");
  locate->add_option("--truth", c.truth_path, "Truth CSV (report_id, lat, lon), drawn in --png");
  AddDuplicateCellsOption(*locate, c.duplicate_cells);
  locate->add_option("-o,--output", c.output, "Result file (written atomically); default stdout");
}

int RunLocate(LocateCommand& c) {
  CheckMaxImagePixels(c.max_image_pixels);
  const bool has_reports = !c.inputs.reports_path.empty() || !c.inputs.request_path.empty();
  if (!c.inputs.reports_path.empty() && !c.inputs.request_path.empty()) {
    throw UsageError("locate: give --reports or --request, not both");
  }
  if (!c.image.empty() && (!c.inputs.shots_path.empty() || !c.inputs.reports_path.empty())) {
    throw UsageError("locate: one image goes alone or with --request; use --shots for many");
  }
  const bool has_shots = !c.image.empty() || !c.inputs.shots_path.empty();
  if (!has_reports && !has_shots) {
    throw UsageError("locate: give reports (--reports, --request) and/or shots (image, --shots)");
  }
  if (has_reports && c.inputs.cells_path.empty()) throw UsageError("locate: reports need --cells");
  if (has_shots && c.inputs.map_path.empty()) throw UsageError("locate: shots need --map");
  std::optional<RadioMethod> method;
  if (!c.radio_method.empty()) {
    method = ParseRadioMethod(c.radio_method);
    if (!method) throw UsageError("locate: unknown --radio-method '" + c.radio_method + "'");
    if (IsFingerprintMethod(*method) && c.fingerprint_path.empty()) {
      throw UsageError("locate: --radio-method " + c.radio_method + " needs --fingerprint");
    }
  }
  c.options.radio_method = method;
  c.vision.seed = c.options.fusion.seed;
  c.vision.Check();
  c.options.Check();
  if (!c.output.empty()) CheckOutputFolder(c.output);
  if (!c.png.empty()) CheckOutputFolder(c.png);
  c.inputs.reports.duplicate_cells = ParseDuplicateCells(c.duplicate_cells);
  if (!has_reports) c.inputs.cells_path.clear();
  LocalizerInputs inputs = LoadLocalizerInputs(c.inputs);
  if (!c.image.empty()) {
    ShotRecord record;
    record.image = c.image;
    record.image_path = c.image;
    if (!inputs.reports.empty()) record.report_id = inputs.reports.front().report_id;
    inputs.shots.push_back(record);
  }
  std::vector<TruthRecord> truth;
  if (!c.truth_path.empty()) truth = ReadTruthFile(c.truth_path);

  std::shared_ptr<FingerprintModel> fingerprint;
  if (!c.fingerprint_path.empty()) {
    fingerprint = std::make_shared<FingerprintModel>(FingerprintModel::Read(c.fingerprint_path));
  }
  std::unique_ptr<RadioSetup> setup;
  if (has_reports) {
    RadioModelSpec spec;
    if (!c.model_path.empty()) {
      spec = ReadRadioModelFile(c.model_path);
    } else if (fingerprint) {
      spec = fingerprint->model_spec();
    } else {
      LogInfo() << "locate: no --model; the default log-distance model";
    }
    std::optional<Geodetic> origin;
    if (fingerprint) {
      origin = fingerprint->frame_origin();
    } else if (inputs.map && inputs.map->origin) {
      origin = *inputs.map->origin;
    }
    setup = std::make_unique<RadioSetup>(inputs.cells, spec, c.inputs.cells_path, origin);
    if (fingerprint) fingerprint->Bind(*setup);
  }
  std::unique_ptr<VisionLocalizer> vision;
  if (has_shots)
    vision = std::make_unique<VisionLocalizer>(*inputs.map, c.vision, c.inputs.map_path);
  const Locator locator(setup.get(), fingerprint, vision.get(), c.options);

  Progress progress(c.options.smoothing  ? "filter steps (backward, then forward)"
                    : c.options.tracking ? "reports tracked"
                                         : "reports and shots located",
                    LocateSteps(locator, inputs.reports, inputs.shots));
  const std::vector<LocateResult> results = LocateAll(
      locator, inputs.reports, inputs.shots,
      [&](const ShotRecord& record) {
        return LoadShotOfRecord(record, c.inputs.shots_path, c.intrinsics_path, *inputs.map,
                                c.max_image_pixels);
      },
      [&progress]() { progress.Advance(); });
  progress.Finish();
  const bool pretty =
      results.size() == 1 && c.inputs.reports_path.empty() && c.inputs.shots_path.empty();
  std::ostringstream out;
  size_t placed = 0;
  for (const LocateResult& result : results) {
    placed += result.estimate.status == "failed" ? 0 : 1;
    const nlohmann::ordered_json json = LocateResultJson(locator, result);
    out << DumpResultJson(json, pretty) << "\n";
  }
  if (!c.png.empty() && !results.empty()) {
    WritePng(c.png, DrawLocateResult(locator, results.front(), inputs.cells, truth));
  }
  if (c.output.empty()) {
    std::cout << out.str();
  } else {
    WriteFileAtomically(c.output, out.str());
  }
  LogInfo() << placed << " of " << results.size() << " located";
  return static_cast<int>(kExitSuccess);
}

}  // namespace bimodal
