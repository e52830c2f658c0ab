// What the localizer's commands share on the command line: the duplicate
// cells option, and a shot loaded with errors that name its CSV row.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "localizer/shot.h"
#include "shared/map/map.h"
#include "shared/tables/reports.h"
#include "shared/tables/shots.h"

namespace bimodal {

// A result (nlohmann::json or ordered_json) as JSON text, on one line or
// indented. Text from the input that is not UTF-8 (a report id, a shot's
// name) is written with U+FFFD in place of the bad bytes, not refused
// halfway through the results.
template <typename Json>
std::string DumpResultJson(const Json& json, bool pretty) {
  return json.dump(pretty ? 2 : -1, ' ', false, Json::error_handler_t::replace);
}

// --duplicate-cells (inspect, radio, calibrate, fingerprint, locate).
void AddDuplicateCellsOption(CLI::App& command, std::string& value);
DuplicateCells ParseDuplicateCells(const std::string& value);

// --occupancy-flat-share (radio, fingerprint, locate; crossval).
void AddOccupancyOption(CLI::App& command, double& flat_share);

// The shot of `record`; with a `shots_path`, errors about the image also name
// the CSV's line and field.
Shot LoadShotOfRecord(const ShotRecord& record, const std::string& shots_path,
                      const std::string& intrinsics_path, const Map& map, int64_t max_image_pixels);

}  // namespace bimodal
