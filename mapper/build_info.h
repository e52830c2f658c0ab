// How a map was built: the project version, the options and the inputs with
// their sizes and checksums, stored in the map (BuildInfo). No time stamp, so
// that a rebuild from the same inputs gives the same bytes.
#pragma once

#include <string>
#include <vector>

#include "shared/map/map.h"

namespace bimodal {

// Size and CRC-32 of a file, or of every regular file directly inside a
// folder (one record each, in name order). Throws IoError when unreadable.
std::vector<InputRecord> DescribeInput(const std::string& path);

// Starts a BuildInfo with the project version.
BuildInfo NewBuildInfo();

// Records kRegistrationRmsParameter: the root mean square of `residuals`
// (distances of the key frames to what the map was registered to, every one
// counted, outliers of the fit too). Returns it. `residuals` must not be empty.
double RecordRegistrationRms(const std::vector<double>& residuals, BuildInfo* build);

}  // namespace bimodal
