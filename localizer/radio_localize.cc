#include "localizer/radio_localize.h"

#include <utility>

#include "shared/util/error.h"
#include "shared/util/log.h"

namespace bimodal {
namespace {

using Json = nlohmann::ordered_json;

Geodetic MeanPosition(const std::vector<CellRecord>& records, const std::string& source) {
  if (records.empty()) throw InputError(source, 0, "cell_id", "the cells table has no cell");
  Geodetic mean;
  for (const CellRecord& record : records) {
    mean.lat_deg += record.position.lat_deg;
    mean.lon_deg += record.position.lon_deg;
  }
  mean.lat_deg /= static_cast<double>(records.size());
  mean.lon_deg /= static_cast<double>(records.size());
  return mean;
}

}  // namespace

Json Matrix2Json(const Eigen::Matrix2d& matrix) {
  return Json::array(
      {Json::array({matrix(0, 0), matrix(0, 1)}), Json::array({matrix(1, 0), matrix(1, 1)})});
}

Json LocationJson(const EnuFrame& frame, const Eigen::Vector2d& position_in_enu) {
  const Geodetic location =
      frame.ToGeodetic(Eigen::Vector3d(position_in_enu.x(), position_in_enu.y(), 0.0));
  return {{"lat", location.lat_deg}, {"lng", location.lon_deg}};
}

Json RadioObservationJson(const RadioObservation& observation) {
  Json unknown = Json::array();
  for (const std::string& id : observation.unknown_cell_ids) unknown.push_back(id);
  return {{"cells_heard", observation.cells_heard},
          {"cells_known", observation.links.size()},
          {"unknown_cells", std::move(unknown)}};
}

RadioSetup::RadioSetup(const std::vector<CellRecord>& records, const RadioModelSpec& spec,
                       const std::string& cells_source, const std::optional<Geodetic>& origin)
    : frame_(origin ? *origin : MeanPosition(records, cells_source)), spec_(spec) {
  if (records.empty()) throw InputError(cells_source, 0, "cell_id", "the cells table has no cell");
  cells_ = MakeRadioCells(records, frame_, RadioCellsOptions(), cells_source);
  const std::vector<std::string> unmatched = ApplyCellOverrides(spec_, cells_);
  if (!unmatched.empty()) {
    LogWarning() << "radio model: " << unmatched.size()
                 << " cells of the model are not in the cells table (first: '" << unmatched[0]
                 << "')";
  }
  model_ = MakePropagationModel(spec_);
  context_.model = model_.get();
  context_.shadowing_correlation = spec_.shadowing_correlation;
  context_.receiver_height_m = spec_.receiver_height_m;
  index_ = std::make_unique<CellIndex>(cells_);
}

RadioObservation RadioSetup::Observe(const Report& report) const {
  return bimodal::Observe(report, *index_);
}

Json RadioFixJson(const RadioFix& fix, const EnuFrame& frame) {
  Json out;
  out["method"] = RadioMethodName(fix.method);
  out["status"] = RadioStatusName(fix.status);
  if (!fix.reason.empty()) out["reason"] = fix.reason;
  if (fix.status != RadioStatus::kFailed) {
    out["location"] = LocationJson(frame, fix.position_in_enu);
    out["accuracy"] = fix.radius_m;
    out["covariance_enu"] = Matrix2Json(fix.covariance);
  }
  out["cells_used"] = fix.cells_used;
  if (fix.circles > 0) out["circles"] = fix.circles;
  out["iterations"] = fix.iterations;
  return out;
}

Json RadioResultJson(const Report& report, const RadioObservation& observation,
                     const std::vector<RadioFix>& fixes, const EnuFrame& frame) {
  Json out;
  // A geolocation-API request has no id: nothing to echo.
  if (!report.report_id.empty()) out["report_id"] = report.report_id;
  if (report.track_id) out["track_id"] = *report.track_id;
  if (report.time_s) out["time_s"] = *report.time_s;
  Json estimates = Json::array();
  for (const RadioFix& fix : fixes) estimates.push_back(RadioFixJson(fix, frame));
  if (!estimates.empty()) {
    const Json& first = estimates.front();
    for (const char* key : {"status", "reason", "location", "accuracy"}) {
      if (first.contains(key)) out[key] = first[key];
    }
  }
  out["radio"] = RadioObservationJson(observation);
  out["estimates"] = std::move(estimates);
  return out;
}

}  // namespace bimodal
