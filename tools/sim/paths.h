// Where cameras and phones go: the reference video's route through every
// street in both directions, phone tracks as random walks on the street
// graph, and the camera orientation convention.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "shared/geometry/rigid3.h"
#include "shared/util/random.h"
#include "tools/sim/city.h"
#include "tools/sim/options.h"

namespace bimodal {

// A camera at `centre` (ENU) looking along heading `heading_rad` (from east,
// counter-clockwise, so pi/2 looks north), tilted up by `pitch_rad` and rolled
// clockwise (as the camera sees it) by `roll_rad`. Camera axes: x right, y
// down, z forward.
Rigid3d CamFromWorldLooking(const Eigen::Vector3d& centre, double heading_rad, double pitch_rad,
                            double roll_rad);

// The video route as a polyline in ENU: every street is driven in both
// directions on the right-hand side at `lane_offset_m` from its centreline,
// with U-turns at the ends and right or left turns at corners. For the
// "street" layout: along the street and back.
std::vector<Eigen::Vector2d> VideoRoute(const StreetGraph& streets, const std::string& layout,
                                        double lane_offset_m);

struct RouteSample {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double travel_heading_rad = 0.0;  // direction of motion, smoothed through turns
  double time_s = 0.0;
};

// `count` samples at equal arc-length steps from the start to the end of the
// polyline; the heading is the chord over +/- `smoothing_m`, so turns sweep.
std::vector<RouteSample> SampleRoute(const std::vector<Eigen::Vector2d>& polyline, int count,
                                     double speed_mps, double smoothing_m);

struct TrackPoint {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double time_s = 0.0;
};

// A phone walking on the sidewalk (or driving in the right lane) through the
// streets, turning at random at intersections (never straight back, except
// at dead ends), with a report every interval_min_s..interval_max_s.
std::vector<TrackPoint> MakeTrack(const City& city, const TrackOptions& options, bool driving,
                                  Random& random);

}  // namespace bimodal
