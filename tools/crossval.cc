// crossval: grouped k-fold cross-validation of the radio estimators on
// drive-test data (tools/eval/radio_crossval.h): results for `evaluate`,
// the calibration and fingerprint figures of every fold, and the summary
// table of the pooled results.
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "localizer/command_options.h"
#include "localizer/inputs.h"
#include "shared/util/cli.h"
#include "shared/util/command.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/log.h"
#include "tools/eval/metrics.h"
#include "tools/eval/radio_crossval.h"

namespace bimodal {
namespace {

int Main(int argc, char** argv) {
  CLI::App app{
      "crossval: grouped k-fold cross-validation of the radio estimators on reports with "
      "truth (tracks never split; fold = track_id mod folds). Per fold, on its training "
      "tracks: calibration (censored, per cell), fingerprint; then fingerprint, ml, wnls, "
      "circles, knn, strongest and centroid place the fold's reports. Writes the pooled "
      "results (JSON Lines, for evaluate) and a JSON report of every fold; prints the "
      "summary table.",
      "crossval"};
  CommonFlags flags;
  AddCommonFlags(app, "crossval", flags);
  LocalizerInputOptions inputs;
  std::string truth_path;
  std::string output;
  std::string report_path;
  CrossValidationOptions options;
  std::string track_method;
  app.add_option("--cells", inputs.cells_path, "Cells CSV")->required();
  app.add_option("--reports", inputs.reports_path, "Measurement reports CSV with track_id")
      ->required();
  app.add_option("--truth", truth_path, "Truth CSV: report_id, lat, lon")->required();
  app.add_option("--folds", options.folds, "Folds (track_id mod folds)")->capture_default_str();
  app.add_option("--fold", options.only_fold, "Run this fold alone (-1: all)")
      ->capture_default_str();
  app.add_option("--test-every", options.test_every,
                 "Place every n-th test report of a fold (1: all)")
      ->capture_default_str();
  app.add_option("--threads", options.threads, "Worker threads for placing reports")
      ->capture_default_str();
  FingerprintOptions& f = options.fingerprint.fingerprint;
  app.add_option("--step", f.step_m, "Fingerprint grid spacing (m)")->capture_default_str();
  app.add_option("--bandwidth", f.bandwidth_m, "Fingerprint kernel 1-sigma (m)")
      ->capture_default_str();
  app.add_option("--prior-weight", f.prior_weight, "The model's weight at a node, in reports")
      ->capture_default_str();
  app.add_option("--neighbours", f.neighbours, "k of nearest-neighbour matching")
      ->capture_default_str();
  app.add_option("--unheard-weight", f.unheard_weight,
                 "Weight of the cells not heard in the fingerprint likelihood (0 to 1)")
      ->capture_default_str();
  app.add_option("--min-spread", f.min_spread_db, "Fingerprint spread floor (dB)")
      ->capture_default_str();
  app.add_option("--outlier-share", f.outlier_share, "Fingerprint outlier share")
      ->capture_default_str();
  app.add_option("--offset-sigma", f.offset_sigma_db,
                 "Fingerprint: 1-sigma of a report's common power offset (dB; 0: none)")
      ->capture_default_str();
  app.add_option("--estimate-radius", f.estimate_radius_m,
                 "Fingerprint estimate: posterior mean within this distance of the mode (m)")
      ->capture_default_str();
  app.add_option("--grid-nodes", options.fingerprint.estimator.grid_nodes,
                 "Nodes per side of each grid pass of ml and fingerprint")
      ->capture_default_str();
  AddOccupancyOption(app, options.fingerprint.estimator.occupancy_flat_share);
  std::vector<std::string> methods;
  app.add_option("--methods", methods,
                 "Estimators (default: fingerprint, ml, wnls, circles, knn, strongest, centroid)")
      ->delimiter(',');
  app.add_flag("--track", options.track,
               "Also track every test track through all its reports with the fusion filter "
               "(localizer locate --track) on the fold's fingerprint: estimate 'track'");
  app.add_flag("--smooth", options.locate.smoothing,
               "With --track: the two-filter smoother too (localizer locate --track --smooth): "
               "estimate 'smoothed' beside the filter's 'track'");
  FusionOptions& fusion = options.locate.fusion;
  app.add_option("--particles", fusion.particles, "Tracking: particles (the most)")
      ->capture_default_str();
  app.add_option("--track-radio-power", fusion.track_radio_power,
                 "Tracking: power on each report's radio likelihood")
      ->capture_default_str();
  app.add_option("--acceleration", fusion.acceleration_sigma_mps2,
                 "Tracking: 1-sigma acceleration per axis (m/s^2)")
      ->capture_default_str();
  app.add_option("--max-speed", fusion.max_speed_mps, "Tracking: fastest speed (m/s)")
      ->capture_default_str();
  app.add_flag("--track-occupancy", fusion.track_occupancy,
               "Tracking: weigh the occupancy prior too");
  app.add_option("--track-method", track_method,
                 "Tracking: the radio fix fresh particles are drawn about (default knn)");
  app.add_option("-o,--output", output, "Results (JSON Lines, written atomically)")->required();
  app.add_option("--report", report_path, "Per-fold figures (JSON, written atomically)");
  if (const auto done = ParseCommandLine(app, argc, argv)) return *done;
  return RunCommand("crossval", [&]() {
    flags.Apply();
    if (!methods.empty()) {
      options.methods.clear();
      for (const std::string& name : methods) {
        const std::optional<RadioMethod> method = ParseRadioMethod(name);
        if (!method) throw UsageError("crossval: unknown method '" + name + "'");
        options.methods.push_back(*method);
      }
    }
    if (!track_method.empty()) {
      options.locate.radio_method = ParseRadioMethod(track_method);
      if (!options.locate.radio_method) {
        throw UsageError("crossval: unknown --track-method '" + track_method + "'");
      }
    }
    options.Check();
    CheckOutputFolder(output);
    if (!report_path.empty()) CheckOutputFolder(report_path);
    inputs.reports.duplicate_cells = DuplicateCells::kKeepFirst;
    const LocalizerInputs loaded = LoadLocalizerInputs(inputs);
    const std::vector<TruthRecord> truth = ReadTruthFile(truth_path);
    const CrossValidationResult result = CrossValidateRadio(
        loaded.cells, inputs.cells_path, loaded.reports, truth, inputs.reports_path, options);
    WriteFileAtomically(output, result.results_jsonl);
    nlohmann::ordered_json report = nlohmann::ordered_json::array();
    for (const FoldReport& fold : result.folds) {
      report.push_back(FoldReportJson(fold, options.methods));
    }
    if (!report_path.empty()) WriteFileAtomically(report_path, report.dump(2) + "\n");
    std::cout << SummaryTable(SummarizeByMethod(ScoreResults(output, truth, "result")));
    return static_cast<int>(kExitSuccess);
  });
}

}  // namespace
}  // namespace bimodal

int main(int argc, char** argv) { return bimodal::Main(argc, argv); }
