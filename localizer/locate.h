// The complete localizer (issue 10): each measurement report and/or shot
// placed by fusing radio and vision in the particle filter of fusion.h, one
// at a time or tracked over a phone's reports.
//
// Per report: the radio estimator's fix and the report's likelihood (the
// fingerprint's when there is one, else the propagation model's), its search
// area; the report's shot (by report_id) placed by vision with retrieval
// restricted to the radio fix's radius times `vision_search_factor` (plus a
// margin) about it; the shot's posed places as candidates; the filter.
// Positions are fused in the radio setup's ENU frame (the fingerprint's, else
// the map's origin); the results carry WGS84.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "localizer/fingerprint.h"
#include "localizer/fusion.h"
#include "localizer/radio_localize.h"
#include "localizer/vision.h"

namespace bimodal {

struct LocateOptions {
  FusionOptions fusion;
  RadioEstimatorOptions radio;
  // The radio fix reported and used by the proposal; default: with a
  // fingerprint, fingerprint (knn when tracking), else ml.
  std::optional<RadioMethod> radio_method;
  // Retrieval restricted to radius * factor + margin about the radio fix (0:
  // not restricted).
  double vision_search_factor = 2.0;
  double vision_search_margin_m = 50.0;
  bool tracking = false;  // reports of a track_id in time order share a filter
  // With tracking: each estimate from all the track's reports (the
  // two-filter smoother, FusionFilter::Smooth), not only those up to it.
  bool smoothing = false;

  void Check() const;  // ConfigError naming the field
};

class Locator {
 public:
  // `setup` is null for vision alone, `vision` null for radio alone (not
  // both). With both, the map must be geo-registered (ConfigError). A
  // fingerprint must be bound to `setup`. All must outlive the locator.
  Locator(const RadioSetup* setup, std::shared_ptr<const FingerprintModel> fingerprint,
          const VisionLocalizer* vision, const LocateOptions& options);

  RadioEvidence RadioOf(const Report& report) const;
  // The shot placed by vision, its retrieval restricted by `radio`'s fix.
  VisionResult PlaceShot(const Shot& shot, const RadioEvidence* radio) const;
  // The posed places of `result` as candidates in the fusion frame.
  VisionEvidence VisionOf(const VisionResult& result) const;

  // The frame positions are fused in.
  const EnuFrame& frame() const { return *frame_; }
  const LocateOptions& options() const { return options_; }
  const VisionLocalizer* vision() const { return vision_; }
  const RadioSetup* setup() const { return setup_; }
  // Whether results have WGS84 locations (radio, or a geo-registered map).
  bool geographic() const;

  // Between the map's frame and the fusion frame (horizontal).
  Eigen::Vector2d MapToFusion(const Eigen::Vector3d& position_in_map) const;
  Eigen::Vector2d FusionToMap(const Eigen::Vector2d& position_in_enu) const;

 private:
  const RadioSetup* setup_;
  std::shared_ptr<const FingerprintModel> fingerprint_;
  const VisionLocalizer* vision_;
  LocateOptions options_;
  std::unique_ptr<RadioEstimator> estimator_;
  std::optional<EnuFrame> frame_;
  std::optional<EnuFrame> map_frame_;
};

// One located report or shot.
struct LocateResult {
  const Report* report = nullptr;        // null for a shot without a report
  const ShotRecord* shot = nullptr;      // null for a report without a shot
  std::optional<RadioEvidence> radio;    // with a report
  std::optional<VisionResult> vision;    // with a shot
  std::optional<VisionEvidence> visual;  // its candidates
  FusionEstimate estimate;
  // With smoothing, every tracked result: the forward filter's estimate;
  // `estimate` is the smoother's where `smoothed` (not at a track's last
  // report, nor the last before a gap: there it is the filter's).
  std::optional<FusionEstimate> filtered;
  bool smoothed = false;
};

// Locates every report (with the shot whose report_id it is) and every shot
// without a report, in input order (reports first). Tracking: the reports of
// each track_id with a time_s in time order through one filter, the others
// alone; with smoothing, a second filter runs through each track backward
// first and keeps its thinned clouds for the smoother. `load_shot` reads a
// shot's image (throws on a bad one); `on_step` is called after each filter
// update (for progress): once per result, and with smoothing once more per
// tracked report, in the backward pass; LocateSteps(...) times in all. The
// return value is in input order. Only the first result keeps its particle
// cloud (FusionEstimate::cloud), for the picture.
std::vector<LocateResult> LocateAll(const Locator& locator, const std::vector<Report>& reports,
                                    const std::vector<ShotRecord>& shots,
                                    const std::function<Shot(const ShotRecord&)>& load_shot,
                                    const std::function<void()>& on_step = {});

// How many times LocateAll calls on_step for these inputs.
size_t LocateSteps(const Locator& locator, const std::vector<Report>& reports,
                   const std::vector<ShotRecord>& shots);

// The fused estimate as an "estimates" entry: method "fused", status,
// location (when geographic), accuracy.
nlohmann::ordered_json FusedFixJson(const Locator& locator, const FusionEstimate& estimate);

// FORMATS.md's localization result: report_id, track_id, time_s (and image)
// echoed; status, location, accuracy, covariance_enu; the chosen place's
// pose when vision decided; "modalities_used"; "radio" and "vision" with how
// each fared; "filter" with particles, iterations, powers, error means,
// acceptance, the relocated share; "estimates" with the fused, radio and
// vision fixes for `evaluate`.
nlohmann::ordered_json LocateResultJson(const Locator& locator, const LocateResult& result);

}  // namespace bimodal
