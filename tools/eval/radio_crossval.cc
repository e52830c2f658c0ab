#include "tools/eval/radio_crossval.h"

#include <algorithm>
#include <map>
#include <set>
#include <thread>

#include "localizer/radio_localize.h"
#include "localizer/radio_training.h"
#include "shared/util/error.h"
#include "shared/util/log.h"
#include "shared/util/progress.h"
#include "shared/util/timer.h"

namespace bimodal {
namespace {

using Json = nlohmann::ordered_json;

Json FitJson(const CalibrationFit& fit) {
  return {{"ref_power_dbm", fit.ref_power_dbm},
          {"path_loss_exponent", fit.path_loss_exponent},
          {"shadowing_sigma_db", fit.shadowing_sigma_db},
          {"shadowing_correlation", fit.shadowing_correlation},
          {"missing_share", fit.missing_share},
          {"heard_links", fit.heard_links},
          {"saturated_links", fit.saturated_links},
          {"unheard_links", fit.unheard_links},
          {"cells_fitted", fit.cells_fitted},
          {"seconds", fit.seconds}};
}

}  // namespace

void CrossValidationOptions::Check() const {
  CheckOption(folds >= 2, "crossval folds must be >= 2");
  CheckOption(only_fold < folds, "crossval only_fold must be below folds");
  CheckOption(test_every >= 1, "crossval test_every must be >= 1");
  CheckOption(threads >= 1, "crossval threads must be >= 1");
  CheckOption(!methods.empty(), "crossval needs at least one method");
  calibration.Check();
  fingerprint.Check();
  CheckOption(track || !locate.smoothing, "crossval smoothing needs tracking");
  if (track) {
    LocateOptions tracking = locate;  // as the folds use it
    tracking.tracking = true;
    tracking.Check();
  }
}

CrossValidationResult CrossValidateRadio(const std::vector<CellRecord>& cells,
                                         const std::string& cells_source,
                                         const std::vector<Report>& reports,
                                         const std::vector<TruthRecord>& truth,
                                         const std::string& reports_source,
                                         const CrossValidationOptions& options) {
  options.Check();
  // One frame and one cell order for every fold: the training sets of the
  // raw setup index the calibrated setups' cells alike.
  const RadioSetup raw(cells, RadioModelSpec(), cells_source);
  const TrainingSet all = MakeTrainingSet(raw, reports, truth, reports_source);
  CrossValidationResult result;
  for (int fold = 0; fold < options.folds; ++fold) {
    if (options.only_fold >= 0 && fold != options.only_fold) continue;
    const TrainingSet training = SelectFold(all, fold, options.folds, false);
    std::vector<const Report*> test;
    for (const Report& report : reports) {
      if (TrackFold(report.track_id.value_or(""), options.folds) == fold) test.push_back(&report);
    }
    if (training.reports.empty() || test.empty()) {
      LogWarning() << "crossval: fold " << fold << " has " << training.reports.size()
                   << " training and " << test.size() << " test reports; skipped";
      continue;
    }
    std::vector<const Report*> placed;
    for (size_t i = 0; i < test.size(); i += static_cast<size_t>(options.test_every)) {
      placed.push_back(test[i]);
    }
    FoldReport report;
    report.fold = fold;
    report.training_reports = static_cast<int>(training.reports.size());
    std::set<std::string> tracks;
    for (const TrainingReport& r : training.reports) tracks.insert(r.track_id);
    report.training_tracks = static_cast<int>(tracks.size());
    report.test_reports = static_cast<int>(placed.size());
    LogInfo() << "crossval: fold " << fold << ": " << training.reports.size()
              << " training reports (" << tracks.size() << " tracks), " << placed.size()
              << " test reports";

    CalibrationOptions heard = options.calibration;
    heard.censoring = false;
    heard.per_cell = false;
    FitLogDistance(raw, training, heard, reports_source, &report.heard_only);
    const RadioModelSpec spec =
        FitLogDistance(raw, training, options.calibration, reports_source, &report.censored);
    const RadioSetup setup(cells, spec, cells_source, raw.frame().origin());
    const Timer timer;
    auto model =
        std::make_shared<FingerprintModel>(TrainFingerprint(setup, training, options.fingerprint));
    report.fingerprint_seconds = timer.ElapsedSeconds();
    model->Bind(setup);
    report.fingerprint_bytes = model->Serialize().size();
    report.fingerprint_nodes = model->num_nodes();
    report.fingerprint_entries = model->num_entries();
    report.temperature = model->meta().temperature;
    report.neighbour_radius_m = model->meta().neighbour_radius_m;

    std::vector<std::unique_ptr<RadioEstimator>> estimators;
    for (const RadioMethod method : options.methods) {
      estimators.push_back(MakeAnyRadioEstimator(method, options.fingerprint.estimator, model));
    }
    // Tracking first (one thread: a track is sequential), so that its fix
    // joins each placed report's line.
    std::map<std::string, Json> tracked;
    if (options.track) {
      std::vector<Report> track_reports;
      for (const Report* r : test) track_reports.push_back(*r);
      LocateOptions locate = options.locate;
      locate.tracking = true;
      locate.radio = options.fingerprint.estimator;
      const Locator locator(&setup, model, nullptr, locate);
      Progress track_progress(
          "fold " + std::to_string(fold) +
              (locate.smoothing ? " filter steps (backward, then forward)" : " reports tracked"),
          LocateSteps(locator, track_reports, {}));
      const Timer track_timer;
      const std::vector<LocateResult> results = LocateAll(
          locator, track_reports, {}, {}, [&track_progress]() { track_progress.Advance(); });
      track_progress.Finish();
      report.track_seconds_per_report =
          track_timer.ElapsedSeconds() / static_cast<double>(std::max<size_t>(results.size(), 1));
      for (const LocateResult& r : results) {
        // The filter's estimate is "track"; with smoothing the smoother's
        // "smoothed" (the filter's at a track's last report).
        Json fix = FusedFixJson(locator, r.filtered ? *r.filtered : r.estimate);
        fix["method"] = "track";
        Json line = Json::array({std::move(fix)});
        if (locate.smoothing) {
          Json smoothed = FusedFixJson(locator, r.estimate);
          smoothed["method"] = "smoothed";
          line.push_back(std::move(smoothed));
        }
        tracked[r.report->report_id] = std::move(line);
      }
    }
    std::vector<std::string> lines(placed.size());
    std::vector<std::vector<double>> seconds(static_cast<size_t>(options.threads),
                                             std::vector<double>(estimators.size(), 0.0));
    Progress progress("fold " + std::to_string(fold) + " reports placed", placed.size());
    auto work = [&](int thread) {
      for (size_t i = static_cast<size_t>(thread); i < placed.size();
           i += static_cast<size_t>(options.threads)) {
        const RadioObservation observation = setup.Observe(*placed[i]);
        std::vector<RadioFix> fixes;
        for (size_t m = 0; m < estimators.size(); ++m) {
          const Timer method_timer;
          fixes.push_back(estimators[m]->Estimate(observation, setup.context()));
          seconds[static_cast<size_t>(thread)][m] += method_timer.ElapsedSeconds();
        }
        Json json = RadioResultJson(*placed[i], observation, fixes, setup.frame());
        json["fold"] = fold;
        const auto track = tracked.find(placed[i]->report_id);
        if (track != tracked.end()) {
          for (const Json& fix : track->second) json["estimates"].push_back(fix);
        }
        lines[i] = json.dump();
        if (thread == 0) progress.Advance(static_cast<size_t>(options.threads));
      }
    };
    std::vector<std::thread> workers;
    for (int t = 1; t < options.threads; ++t) workers.emplace_back(work, t);
    work(0);
    for (std::thread& worker : workers) worker.join();
    progress.Finish();
    report.seconds_per_report.assign(estimators.size(), 0.0);
    for (const auto& per_thread : seconds) {
      for (size_t m = 0; m < estimators.size(); ++m) {
        report.seconds_per_report[m] += per_thread[m] / static_cast<double>(placed.size());
      }
    }
    for (const std::string& line : lines) result.results_jsonl += line + "\n";
    result.folds.push_back(std::move(report));
  }
  if (result.folds.empty()) {
    throw InputError(reports_source, 0, "track_id",
                     "no fold has both training and test reports: cross-validation needs at "
                     "least two tracks");
  }
  return result;
}

Json FoldReportJson(const FoldReport& fold, const std::vector<RadioMethod>& methods) {
  Json seconds;
  for (size_t m = 0; m < methods.size() && m < fold.seconds_per_report.size(); ++m) {
    seconds[std::string(RadioMethodName(methods[m]))] = fold.seconds_per_report[m];
  }
  return {{"fold", fold.fold},
          {"training_reports", fold.training_reports},
          {"training_tracks", fold.training_tracks},
          {"test_reports", fold.test_reports},
          {"heard_only_pooled_fit", FitJson(fold.heard_only)},
          {"censored_per_cell_fit", FitJson(fold.censored)},
          {"fingerprint",
           {{"seconds", fold.fingerprint_seconds},
            {"bytes", fold.fingerprint_bytes},
            {"nodes", fold.fingerprint_nodes},
            {"entries", fold.fingerprint_entries},
            {"temperature", fold.temperature},
            {"knn_radius_m", fold.neighbour_radius_m}}},
          {"seconds_per_report", seconds},
          {"track_seconds_per_report", fold.track_seconds_per_report}};
}

}  // namespace bimodal
