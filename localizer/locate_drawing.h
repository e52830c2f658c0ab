// The paper's figure 7 for one result: a top view (north up) of the map's
// landmarks (grey), the cells (blue triangles), the particle cloud (dots from
// yellow to red by weight), the radio fix (blue cross), the candidate poses
// (green rings), the estimate with its accuracy circle (red), and the truth
// when known (black cross); a scale bar in metres.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "localizer/locate.h"
#include "shared/tables/cells.h"
#include "shared/tables/truth.h"

namespace bimodal {

cv::Mat DrawLocateResult(const Locator& locator, const LocateResult& result,
                         const std::vector<CellRecord>& cells,
                         const std::vector<TruthRecord>& truth, int size_px = 900);

}  // namespace bimodal
