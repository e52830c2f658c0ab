#include "localizer/locate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "localizer/fingerprint_estimators.h"
#include "localizer/radio_solve.h"
#include "shared/map/pose_json.h"
#include "shared/util/error.h"
#include "shared/util/random.h"

namespace bimodal {

using Json = nlohmann::ordered_json;

void LocateOptions::Check() const {
  fusion.Check();
  radio.Check();
  CheckOption(vision_search_factor >= 0.0, "locate vision_search_factor must be >= 0");
  CheckOption(vision_search_margin_m >= 0.0, "locate vision_search_margin_m must be >= 0");
  CheckOption(!smoothing || tracking, "locate smoothing needs tracking");
  CheckOption(!smoothing || !fusion.track_occupancy,
              "locate smoothing does not take the tracking occupancy prior (it would count twice)");
}

Locator::Locator(const RadioSetup* setup, std::shared_ptr<const FingerprintModel> fingerprint,
                 const VisionLocalizer* vision, const LocateOptions& options)
    : setup_(setup), fingerprint_(std::move(fingerprint)), vision_(vision), options_(options) {
  options_.Check();
  if (!setup_ && !vision_) throw ConfigError("locate needs cells or a map");
  if (vision_ && vision_->map().origin) map_frame_.emplace(*vision_->map().origin);
  if (setup_ && vision_ && !map_frame_) {
    throw ConfigError(
        "locate: the map is not geo-registered, so its positions cannot be fused with radio "
        "(mapper build with geotags, or mapper align --origin)");
  }
  if (setup_) {
    frame_.emplace(setup_->frame());
    // Tracking with a fingerprint defaults to knn: the fix only places fresh
    // particles there, and the fingerprint's grid posterior costs ten times more.
    const RadioMethod with_fingerprint =
        options_.tracking ? RadioMethod::kNearestNeighbours : RadioMethod::kFingerprint;
    const RadioMethod method = options_.radio_method.value_or(
        fingerprint_ ? with_fingerprint : RadioMethod::kMaximumLikelihood);
    estimator_ = MakeAnyRadioEstimator(method, options_.radio, fingerprint_);
  } else if (map_frame_) {
    frame_ = map_frame_;
  } else {
    frame_.emplace(Geodetic{});  // vision alone in the map's own frame: no WGS84
  }
}

Eigen::Vector2d Locator::MapToFusion(const Eigen::Vector3d& position_in_map) const {
  if (!map_frame_ || !setup_) return position_in_map.head<2>();
  return frame_->ToEnu(map_frame_->ToGeodetic(position_in_map)).head<2>();
}

Eigen::Vector2d Locator::FusionToMap(const Eigen::Vector2d& position_in_enu) const {
  if (!map_frame_ || !setup_) return position_in_enu;
  return map_frame_
      ->ToEnu(frame_->ToGeodetic(Eigen::Vector3d(position_in_enu.x(), position_in_enu.y(), 0.0)))
      .head<2>();
}

RadioEvidence Locator::RadioOf(const Report& report) const {
  RadioEvidence evidence;
  evidence.observation = setup_->Observe(report);
  evidence.fix = estimator_->Estimate(evidence.observation, setup_->context());
  if (evidence.observation.links.empty()) return evidence;
  if (fingerprint_) {
    evidence.area = FingerprintSearchBox(*fingerprint_, evidence.observation, setup_->context(),
                                         options_.radio);
    auto likelihood =
        std::make_shared<FingerprintModel::ReportLikelihood>(*fingerprint_, evidence.observation);
    evidence.log_likelihood = [likelihood](const Eigen::Vector2d& x) {
      return likelihood->LogLikelihood(x);
    };
    const double flat_share = options_.radio.occupancy_flat_share;
    if (flat_share < 1.0 && (!options_.tracking || options_.fusion.track_occupancy)) {
      evidence.log_prior = [model = fingerprint_, flat_share](const Eigen::Vector2d& x) {
        return model->LogOccupancy(x, flat_share);
      };
    }
  } else {
    evidence.area = SearchBox(evidence.observation, setup_->context(), options_.radio.search_sigmas,
                              options_.radio.max_range_m);
    auto likelihood = std::make_shared<RssLikelihood>(evidence.observation, setup_->context());
    evidence.log_likelihood = [likelihood](const Eigen::Vector2d& x) {
      return likelihood->LogLikelihood(x);
    };
  }
  return evidence;
}

VisionResult Locator::PlaceShot(const Shot& shot, const RadioEvidence* radio) const {
  std::optional<SearchArea> area;
  if (radio && radio->fix.status != RadioStatus::kFailed && options_.vision_search_factor > 0.0) {
    area = SearchArea{
        FusionToMap(radio->fix.position_in_enu),
        options_.vision_search_factor * radio->fix.radius_m + options_.vision_search_margin_m};
  }
  return vision_->Localize(shot, area);
}

VisionEvidence Locator::VisionOf(const VisionResult& result) const {
  VisionEvidence evidence;
  evidence.accepted = result.accepted;
  const double right = result.accepted ? options_.fusion.vision_prior_accepted
                                       : options_.fusion.vision_prior_rejected;
  const double floor = options_.fusion.min_vision_sigma_m * options_.fusion.min_vision_sigma_m;
  for (size_t i = 0; i < result.places.size(); ++i) {
    const VisualPlace& place = result.places[i];
    if (!place.pose.success || !place.pose.has_covariance || place.probability <= 0.0) continue;
    VisualCandidate candidate;
    candidate.position = MapToFusion(CameraCenterInWorld(place.pose.cam_from_world));
    candidate.covariance = place.pose.center_covariance_in_world.topLeftCorner<2, 2>();
    candidate.covariance.diagonal().array() += place.registration_variance;
    candidate.covariance.diagonal() = candidate.covariance.diagonal().cwiseMax(floor);
    if (!candidate.covariance.allFinite()) continue;
    candidate.prior = right * place.probability;
    candidate.place = static_cast<int>(i);
    evidence.candidates.push_back(candidate);
  }
  return evidence;
}

namespace {

bool Tracked(const Locator& locator, const Report& report) {
  return locator.options().tracking && report.track_id && report.time_s;
}

// The results LocateAll makes, before any is located: every report (with
// the shot of its report_id), then every shot without a report, when there
// is a map to place shots in.
std::vector<LocateResult> PlanResults(const Locator& locator, const std::vector<Report>& reports,
                                      const std::vector<ShotRecord>& shots) {
  std::vector<LocateResult> results;
  std::map<std::string, const ShotRecord*> shot_of_report;
  for (const ShotRecord& shot : shots) {
    if (shot.report_id) shot_of_report.emplace(*shot.report_id, &shot);
  }
  std::set<std::string> report_ids;
  for (const Report& report : reports) {
    LocateResult result;
    result.report = &report;
    const auto shot = shot_of_report.find(report.report_id);
    if (shot != shot_of_report.end() && locator.vision()) result.shot = shot->second;
    report_ids.insert(report.report_id);
    results.push_back(std::move(result));
  }
  if (!locator.vision()) return results;
  for (const ShotRecord& shot : shots) {
    if (shot.report_id && report_ids.count(*shot.report_id)) continue;
    LocateResult result;
    result.shot = &shot;
    results.push_back(std::move(result));
  }
  return results;
}

}  // namespace

size_t LocateSteps(const Locator& locator, const std::vector<Report>& reports,
                   const std::vector<ShotRecord>& shots) {
  size_t steps = 0;
  for (const LocateResult& result : PlanResults(locator, reports, shots)) {
    const bool backward =
        locator.options().smoothing && result.report && Tracked(locator, *result.report);
    steps += backward ? 2 : 1;
  }
  return steps;
}

std::vector<LocateResult> LocateAll(const Locator& locator, const std::vector<Report>& reports,
                                    const std::vector<ShotRecord>& shots,
                                    const std::function<Shot(const ShotRecord&)>& load_shot,
                                    const std::function<void()>& on_step) {
  std::vector<LocateResult> results = PlanResults(locator, reports, shots);
  // Tracks: indices by track id, in time order.
  std::map<std::string, std::vector<size_t>> tracks;
  std::vector<size_t> alone;
  for (size_t i = 0; i < results.size(); ++i) {
    const Report* report = results[i].report;
    if (report && Tracked(locator, *report)) {
      tracks[*report->track_id].push_back(i);
    } else {
      alone.push_back(i);
    }
  }
  // Only the first result keeps its particle cloud (for the picture): a
  // cloud is 24 bytes a particle, 24 MB per thousand reports.
  const auto prepare = [&](LocateResult& result) {
    if (result.report && locator.setup()) result.radio = locator.RadioOf(*result.report);
    if (result.shot) {
      const Shot shot = load_shot(*result.shot);
      result.vision = locator.PlaceShot(shot, result.radio ? &*result.radio : nullptr);
      result.visual = locator.VisionOf(*result.vision);
    }
  };
  const auto update = [](FusionFilter& filter, const LocateResult& result,
                         std::optional<double> time) {
    return filter.Update(time, result.radio ? &*result.radio : nullptr,
                         result.visual ? &*result.visual : nullptr);
  };
  const auto finish = [&](LocateResult& result) {
    if (&result != &results.front()) {
      result.estimate.cloud = {};
      result.estimate.cloud_weights = {};
      if (result.filtered) {
        result.filtered->cloud = {};
        result.filtered->cloud_weights = {};
      }
    }
    if (on_step) on_step();
  };
  FusionOptions options = locator.options().fusion;
  const bool smoothing = locator.options().smoothing;
  for (auto& [track, track_indices] : tracks) {
    std::vector<size_t>& indices = track_indices;  // a lambda cannot capture a binding
    std::stable_sort(indices.begin(), indices.end(), [&](size_t a, size_t b) {
      return *results[a].report->time_s < *results[b].report->time_s;
    });
    const auto time = [&](size_t k) { return *results[indices[k]].report->time_s; };
    // One seed per track, so that a track's results do not depend on the
    // others; the backward filter and the smoother's resampling have their own.
    const uint64_t track_seed = SplitMix64(locator.options().fusion.seed ^ StableHash(track));
    // later[k]: the backward filter's cloud at report k (from the track's
    // last report back to k), thinned.
    std::vector<CloudSample> later(smoothing ? indices.size() : 0);
    if (smoothing) {
      options.seed = SplitMix64(track_seed + 1);
      FusionFilter backward(options);
      for (size_t k = indices.size(); k-- > 0;) {
        prepare(results[indices[k]]);
        const FusionEstimate e = update(backward, results[indices[k]], -time(k));
        if (e.status != "failed") {
          later[k] = backward.Sample(static_cast<size_t>(options.smoother_kernels));
        }
        if (on_step) on_step();
      }
    }
    options.seed = track_seed;
    FusionFilter filter(options);
    Random smoother_random(SplitMix64(track_seed + 2));
    for (size_t k = 0; k < indices.size(); ++k) {
      LocateResult& result = results[indices[k]];
      if (!smoothing) prepare(result);
      result.estimate = update(filter, result, time(k));
      if (smoothing) {
        result.filtered = result.estimate;
        const double dt = k + 1 < indices.size() ? time(k + 1) - time(k) : 0.0;
        if (k + 1 < indices.size() && dt <= options.max_gap_s) {
          std::optional<FusionEstimate> smoothed = filter.Smooth(
              *result.filtered, result.radio ? &*result.radio : nullptr,
              result.visual ? &*result.visual : nullptr, later[k + 1], dt, smoother_random);
          if (smoothed) {
            result.estimate = std::move(*smoothed);
            result.smoothed = true;
          }
        }
      }
      finish(result);
    }
  }
  for (const size_t i : alone) {
    options.seed = SplitMix64(locator.options().fusion.seed + i);
    FusionFilter filter(options);
    prepare(results[i]);
    results[i].estimate = update(filter, results[i], std::nullopt);
    finish(results[i]);
  }
  return results;
}

bool Locator::geographic() const { return setup_ || map_frame_; }

Json FusedFixJson(const Locator& locator, const FusionEstimate& estimate) {
  Json fused = {{"method", "fused"}, {"status", estimate.status}};
  if (estimate.status == "failed") return fused;
  if (locator.geographic())
    fused["location"] = LocationJson(locator.frame(), estimate.position_in_enu);
  fused["accuracy"] = estimate.radius_m;
  fused["iterations"] = estimate.iterations;  // progressive-correction steps (as "filter")
  return fused;
}

Json LocateResultJson(const Locator& locator, const LocateResult& result) {
  const FusionEstimate& e = result.estimate;
  const EnuFrame& frame = locator.frame();
  const bool geographic = locator.geographic();
  Json out;
  if (result.report && !result.report->report_id.empty())
    out["report_id"] = result.report->report_id;
  if (result.shot && result.shot->report_id && !out.contains("report_id")) {
    out["report_id"] = *result.shot->report_id;
  }
  if (result.report && result.report->track_id) out["track_id"] = *result.report->track_id;
  if (result.report && result.report->time_s) out["time_s"] = *result.report->time_s;
  if (result.shot) out["image"] = result.shot->image;
  out["status"] = e.status;
  if (!e.reason.empty()) out["reason"] = e.reason;
  const Json fused = FusedFixJson(locator, e);
  if (e.status != "failed") {
    if (geographic) out["location"] = fused["location"];
    out["accuracy"] = e.radius_m;
    out["covariance_enu"] = Matrix2Json(e.covariance);
    if (locator.options().tracking) out["velocity_enu"] = {e.velocity.x(), e.velocity.y()};
  }
  Json used = Json::array();
  if (e.radio_used) used.push_back("radio");
  if (e.vision_place >= 0) used.push_back("vision");
  out["modalities_used"] = used;
  Json estimates = Json::array({fused});
  if (result.filtered) {
    Json filtered = FusedFixJson(locator, *result.filtered);
    filtered["method"] = "filtered";  // the forward filter's, before smoothing
    estimates.push_back(std::move(filtered));
  }
  if (result.radio) {
    const Json fix = RadioFixJson(result.radio->fix, frame);
    out["radio"] = RadioObservationJson(result.radio->observation);
    out["radio"]["fix"] = fix;
    estimates.push_back(fix);
  }
  if (result.vision) {
    const VisionResult& v = *result.vision;
    Json vision = {{"status", v.accepted ? "accepted" : "rejected"},
                   {"reason", v.reason},
                   {"features", v.num_features},
                   {"matches", v.num_matches},
                   {"candidates", result.visual ? result.visual->candidates.size() : 0},
                   {"right_probability", e.vision_right_probability}};
    const Map& map = locator.vision()->map();
    if (e.vision_place >= 0) {
      const VisualPlace& place = v.places[static_cast<size_t>(e.vision_place)];
      vision["place"] = map.key_frames[place.key_frames.front()].name;
      vision["inliers"] = place.pose.num_inliers;
      vision["pose"] = PoseJson(place.pose.cam_from_world);
      out["pose"] = vision["pose"];
    }
    Json vision_fix = {{"method", "vision"}, {"status", v.accepted ? "ok" : "failed"}};
    if (v.accepted) {
      if (geographic) {
        vision_fix["location"] = LocationJson(frame, locator.MapToFusion(v.position_in_map));
      }
      vision_fix["accuracy"] = v.accuracy;
    }
    estimates.push_back(vision_fix);
    out["vision"] = std::move(vision);
  }
  out["filter"] = {
      {"particles", e.particles},
      {"iterations", e.iterations},
      {"powers", e.powers},
      {"error_means_m", e.error_means},
      {"converged",
       !e.error_means.empty() &&
           e.error_means.back() <= locator.options().fusion.correction.error_mean_threshold_m},
      {"acceptance", e.acceptance},
      {"relocated_share", e.relocated_share},
      {"restarted", e.restarted},
      {"log_evidence", e.log_evidence},
      {"weighted_mean_enu", {e.weighted_mean.x(), e.weighted_mean.y()}}};
  if (locator.options().tracking) out["filter"]["smoothed"] = result.smoothed;
  out["estimates"] = std::move(estimates);
  return out;
}

}  // namespace bimodal
