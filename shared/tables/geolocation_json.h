// One measurement report as the JSON request of public geolocation APIs
// (Google Geolocation API, Mozilla/BeaconDB, Unwired Labs share this shape):
//   {"radioType": "gsm", "cellTowers": [{"mobileCountryCode": 460,
//    "mobileNetworkCode": 0, "locationAreaCode": 6188, "cellId": 26050,
//    "signalStrength": -77, "timingAdvance": 3}]}
// A tower's cell_id in the project is "<lac>-<cellId>" (short form) or
// "<mcc>-<mnc>-<lac>-<cellId>" (long form), whichever the cells table uses.
//
// Reading: `locationAreaCode`, `cellId` and `signalStrength` (dBm, within
// kRssRangeDbm) are required, since a tower without a power cannot be used;
// `mobileCountryCode`/`mobileNetworkCode` fall back to the request's
// `homeMobileCountryCode`/`homeMobileNetworkCode`. `radioType` and unknown
// members (considerIp, wifiAccessPoints, carrier, ...) are ignored. The
// project's own members `report_id`, `track_id` (string or integer) and
// `time_s` (number) are read when present. An empty `cellTowers` gives a
// report without cells (too few cells is the estimator's verdict to give).
// Errors are InputError(file, line, field, message) with the JSON path as the
// field (e.g. "cellTowers[2].signalStrength") and line 0; malformed JSON gives
// the line of the fault and the field "byte <offset>".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>

#include "shared/tables/reports.h"

namespace bimodal {

enum class CellIdForm {
  kShort,  // "<locationAreaCode>-<cellId>"
  kLong,   // "<mobileCountryCode>-<mobileNetworkCode>-<locationAreaCode>-<cellId>"
};

struct CellGlobalId {
  std::optional<int64_t> mcc;  // absent in the short form
  std::optional<int64_t> mnc;
  int64_t lac = 0;
  int64_t cell_id = 0;
};

// Parses either form (non-negative decimal parts); nullopt when `id` is neither.
std::optional<CellGlobalId> ParseCellId(std::string_view id);
// The id in `form`; the long form needs mcc and mnc (returns "" without them).
std::string FormatCellId(const CellGlobalId& id, CellIdForm form);

// Every cell id formed in `form`. Throws InputError.
Report ParseGeolocationRequest(std::string_view json_text, const std::string& name,
                               CellIdForm form = CellIdForm::kShort);
// Per tower, the long form when the cells table knows it, else the short form:
// tables of one network use "<lac>-<cellId>", tables of several need the long form.
Report ParseGeolocationRequest(std::string_view json_text, const std::string& name,
                               const std::unordered_set<std::string>& known_cell_ids);
// "-" reads standard input (named "stdin" in errors).
Report ReadGeolocationRequestFile(const std::string& path, CellIdForm form = CellIdForm::kShort);
Report ReadGeolocationRequestFile(const std::string& path,
                                  const std::unordered_set<std::string>& known_cell_ids);

struct GeolocationWriteOptions {
  std::string radio_type = "gsm";
  // Country and network written for short-form ids (the APIs want both);
  // without them, towers of short-form ids carry no mcc/mnc.
  std::optional<int64_t> mobile_country_code;
  std::optional<int64_t> mobile_network_code;
  // Also write report_id, track_id and time_s: handy for files, but not part of
  // the public APIs, some of which refuse unknown members.
  bool include_report_fields = false;
  bool pretty = false;  // two-space indentation instead of one line
};

// The request for `report`. Every cell id must parse with ParseCellId, else
// InputError(origin, line of the measurement, "cell_id", ...).
std::string WriteGeolocationRequest(const Report& report,
                                    const GeolocationWriteOptions& options = {},
                                    const std::string& origin = "");

}  // namespace bimodal
