#include "shared/tables/geolocation_json.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

using Json = nlohmann::json;

// How a tower's cell id is spelled: one form, or per tower by the cells table.
struct IdPolicy {
  std::optional<CellIdForm> fixed;
  const std::unordered_set<std::string>* known = nullptr;
};

std::optional<int64_t> ParseIdPart(std::string_view part) {
  if (part.empty() ||
      !std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return ParseInt64(part);
}

// Reads the request's members with errors that name the JSON path.
class RequestParser {
 public:
  RequestParser(const std::string& name, IdPolicy policy) : name_(name), policy_(policy) {}

  Report Parse(const Json& request) const {
    if (!request.is_object()) Fail("", "expected a JSON object, got " + TypeOf(request));
    Report report;
    ReadReportFields(request, &report);
    if (const Json* radio_type = Member(request, "radioType")) {
      if (!radio_type->is_string()) {
        Fail("radioType", "expected a string, got " + TypeOf(*radio_type));
      }
    }
    const std::optional<int64_t> home_mcc = Integer(request, "homeMobileCountryCode", "");
    const std::optional<int64_t> home_mnc = Integer(request, "homeMobileNetworkCode", "");
    const Json* towers = Member(request, "cellTowers");
    if (towers == nullptr) Fail("cellTowers", "missing");
    if (!towers->is_array()) Fail("cellTowers", "expected an array, got " + TypeOf(*towers));
    for (size_t i = 0; i < towers->size(); ++i) {
      const std::string path = "cellTowers[" + std::to_string(i) + "]";
      CellMeasurement cell = ReadTower((*towers)[i], path, home_mcc, home_mnc);
      for (size_t j = 0; j < report.cells.size(); ++j) {
        if (report.cells[j].cell_id == cell.cell_id) {
          Fail(path, "cell '" + cell.cell_id + "' appears twice (also cellTowers[" +
                         std::to_string(j) + "])");
        }
      }
      report.cells.push_back(std::move(cell));
    }
    return report;
  }

 private:
  [[noreturn]] void Fail(const std::string& path, const std::string& message) const {
    throw InputError(name_, 0, path, message);
  }

  static std::string TypeOf(const Json& value) { return value.type_name(); }

  static std::string Join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }

  // A present, non-null member, or nullptr.
  static const Json* Member(const Json& object, const char* key) {
    const auto it = object.find(key);
    return it == object.end() || it->is_null() ? nullptr : &*it;
  }

  std::optional<int64_t> Integer(const Json& object, const char* key,
                                 const std::string& path) const {
    const Json* value = Member(object, key);
    if (value == nullptr) return std::nullopt;
    const std::string field = Join(path, key);
    if (!value->is_number_integer()) Fail(field, "expected an integer, got " + TypeOf(*value));
    if (value->is_number_unsigned() &&
        value->get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
      Fail(field, "integer too large: " + value->dump());
    }
    if (value->get<int64_t>() < 0)
      Fail(field, "expected a non-negative integer, got " + value->dump());
    return value->get<int64_t>();
  }

  int64_t RequiredInteger(const Json& object, const char* key, const std::string& path) const {
    const std::optional<int64_t> value = Integer(object, key, path);
    if (!value) Fail(Join(path, key), "missing");
    return *value;
  }

  void ReadReportFields(const Json& request, Report* report) const {
    for (const char* key : {"report_id", "track_id"}) {
      const Json* value = Member(request, key);
      if (value == nullptr) continue;
      if (!value->is_string() && !value->is_number_integer()) {
        Fail(key, "expected a string or an integer, got " + TypeOf(*value));
      }
      const std::string text = value->is_string() ? value->get<std::string>() : value->dump();
      if (std::string_view(key) == "report_id") {
        report->report_id = text;
      } else {
        report->track_id = text;
      }
    }
    if (const Json* time_s = Member(request, "time_s")) {
      if (!time_s->is_number()) Fail("time_s", "expected a number, got " + TypeOf(*time_s));
      report->time_s = time_s->get<double>();
    }
  }

  CellMeasurement ReadTower(const Json& tower, const std::string& path,
                            std::optional<int64_t> home_mcc,
                            std::optional<int64_t> home_mnc) const {
    if (!tower.is_object()) Fail(path, "expected an object, got " + TypeOf(tower));
    CellGlobalId id;
    id.mcc = Integer(tower, "mobileCountryCode", path);
    if (!id.mcc) id.mcc = home_mcc;
    id.mnc = Integer(tower, "mobileNetworkCode", path);
    if (!id.mnc) id.mnc = home_mnc;
    id.lac = RequiredInteger(tower, "locationAreaCode", path);
    id.cell_id = RequiredInteger(tower, "cellId", path);

    CellMeasurement cell;
    cell.cell_id = FormatCellId(id, ChooseForm(id, path));
    const std::string rss_path = Join(path, "signalStrength");
    const Json* rss = Member(tower, "signalStrength");
    if (rss == nullptr) Fail(rss_path, "missing");
    if (!rss->is_number()) Fail(rss_path, "expected a number, got " + TypeOf(*rss));
    cell.rss_dbm = rss->get<double>();
    if (!kRssRangeDbm.Contains(cell.rss_dbm)) {
      Fail(rss_path, "value " + rss->dump() + " outside " + kRssRangeDbm.ToString());
    }
    cell.timing_advance = Integer(tower, "timingAdvance", path);
    return cell;
  }

  CellIdForm ChooseForm(const CellGlobalId& id, const std::string& path) const {
    const bool has_network = id.mcc.has_value() && id.mnc.has_value();
    if (policy_.fixed == CellIdForm::kLong && !has_network) {
      Fail(Join(path, id.mcc ? "mobileNetworkCode" : "mobileCountryCode"),
           "missing, and the long cell id form needs it");
    }
    if (policy_.fixed) return *policy_.fixed;
    const bool long_known =
        has_network && policy_.known->count(FormatCellId(id, CellIdForm::kLong)) > 0;
    return long_known ? CellIdForm::kLong : CellIdForm::kShort;
  }

  const std::string& name_;
  IdPolicy policy_;
};

Report Parse(std::string_view json_text, const std::string& name, IdPolicy policy) {
  Json request;
  try {
    request = Json::parse(json_text.begin(), json_text.end());
  } catch (const Json::parse_error& error) {
    // error.byte is 1-based: the character at which parsing failed.
    const size_t offset = error.byte > 0 ? error.byte - 1 : 0;
    throw InputError(name, LineOfByte(json_text, offset), "byte " + std::to_string(error.byte),
                     std::string("malformed JSON: ") + error.what());
  } catch (const Json::exception& error) {
    // A number beyond a double's range (out_of_range, found by fuzzing).
    throw InputError(name, 0, "", std::string("malformed JSON: ") + error.what());
  }
  return RequestParser(name, policy).Parse(request);
}

}  // namespace

std::optional<CellGlobalId> ParseCellId(std::string_view id) {
  std::vector<int64_t> parts;
  while (true) {
    const size_t dash = id.find('-');
    const std::optional<int64_t> part = ParseIdPart(id.substr(0, dash));
    if (!part) return std::nullopt;
    parts.push_back(*part);
    if (dash == std::string_view::npos) break;
    id.remove_prefix(dash + 1);
  }
  CellGlobalId result;
  if (parts.size() == 2) {
    result.lac = parts[0];
    result.cell_id = parts[1];
  } else if (parts.size() == 4) {
    result.mcc = parts[0];
    result.mnc = parts[1];
    result.lac = parts[2];
    result.cell_id = parts[3];
  } else {
    return std::nullopt;
  }
  return result;
}

std::string FormatCellId(const CellGlobalId& id, CellIdForm form) {
  std::string short_form = std::to_string(id.lac) + "-" + std::to_string(id.cell_id);
  if (form == CellIdForm::kShort) return short_form;
  if (!id.mcc || !id.mnc) return "";
  return std::to_string(*id.mcc) + "-" + std::to_string(*id.mnc) + "-" + short_form;
}

Report ParseGeolocationRequest(std::string_view json_text, const std::string& name,
                               CellIdForm form) {
  return Parse(json_text, name, IdPolicy{form, nullptr});
}

Report ParseGeolocationRequest(std::string_view json_text, const std::string& name,
                               const std::unordered_set<std::string>& known_cell_ids) {
  return Parse(json_text, name, IdPolicy{std::nullopt, &known_cell_ids});
}

namespace {

// The file's text, or standard input's for "-".
std::string ReadRequestText(const std::string& path) {
  if (path != "-") return ReadFileToString(path);
  std::ostringstream text;
  text << std::cin.rdbuf();
  if (std::cin.bad()) throw IoError("stdin", "cannot read the request");
  return text.str();
}

std::string RequestName(const std::string& path) { return path == "-" ? "stdin" : path; }

}  // namespace

Report ReadGeolocationRequestFile(const std::string& path, CellIdForm form) {
  return ParseGeolocationRequest(ReadRequestText(path), RequestName(path), form);
}

Report ReadGeolocationRequestFile(const std::string& path,
                                  const std::unordered_set<std::string>& known_cell_ids) {
  return ParseGeolocationRequest(ReadRequestText(path), RequestName(path), known_cell_ids);
}

std::string WriteGeolocationRequest(const Report& report, const GeolocationWriteOptions& options,
                                    const std::string& origin) {
  // ordered_json keeps the members in the order the APIs document them.
  nlohmann::ordered_json request;
  if (options.include_report_fields) {
    request["report_id"] = report.report_id;
    if (report.track_id) request["track_id"] = *report.track_id;
    if (report.time_s) request["time_s"] = *report.time_s;
  }
  request["radioType"] = options.radio_type;
  request["cellTowers"] = nlohmann::ordered_json::array();
  for (const CellMeasurement& cell : report.cells) {
    const std::optional<CellGlobalId> id = ParseCellId(cell.cell_id);
    if (!id) {
      throw InputError(
          origin, cell.line, "cell_id",
          "cell '" + cell.cell_id + "' is neither <lac>-<cellId> nor <mcc>-<mnc>-<lac>-<cellId>");
    }
    nlohmann::ordered_json tower;
    const std::optional<int64_t> mcc = id->mcc ? id->mcc : options.mobile_country_code;
    const std::optional<int64_t> mnc = id->mnc ? id->mnc : options.mobile_network_code;
    if (mcc) tower["mobileCountryCode"] = *mcc;
    if (mnc) tower["mobileNetworkCode"] = *mnc;
    tower["locationAreaCode"] = id->lac;
    tower["cellId"] = id->cell_id;
    // Whole dBm as an integer, as the APIs document it; -77.5 stays a number.
    const double rounded = std::round(cell.rss_dbm);
    if (rounded == cell.rss_dbm && std::abs(rounded) < 1e9) {
      tower["signalStrength"] = static_cast<int64_t>(rounded);
    } else {
      tower["signalStrength"] = cell.rss_dbm;
    }
    if (cell.timing_advance) tower["timingAdvance"] = *cell.timing_advance;
    request["cellTowers"].push_back(std::move(tower));
  }
  return request.dump(options.pretty ? 2 : -1, ' ', false,
                      nlohmann::json::error_handler_t::replace) +
         "\n";
}

}  // namespace bimodal
