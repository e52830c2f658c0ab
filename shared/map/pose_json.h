// A pose as the JSON results carry it (FORMATS.md, "Localization result"):
// {"cam_from_map": {"qw", "qx", "qy", "qz", "tx", "ty", "tz"},
//  "position_in_map": [x, y, z]}, the camera centre in the map's frame.
#pragma once

#include <nlohmann/json.hpp>

#include "shared/geometry/rigid3.h"

namespace bimodal {

nlohmann::json PoseJson(const Rigid3d& cam_from_map);

}  // namespace bimodal
