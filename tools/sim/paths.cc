#include "tools/sim/paths.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Geometry>

namespace bimodal {
namespace {

// A half circle of radius `radius` about `centre`, from angle `from_rad` to
// `to_rad`, appended to `polyline` (a U-turn).
void AppendArc(const Eigen::Vector2d& centre, double radius, double from_rad, double to_rad,
               std::vector<Eigen::Vector2d>& polyline) {
  constexpr int kSteps = 12;
  for (int k = 0; k <= kSteps; ++k) {
    const double angle = from_rad + (to_rad - from_rad) * k / kSteps;
    polyline.emplace_back(centre + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
}

struct GridLines {
  std::vector<double> x;  // of the north-south streets, west to east
  std::vector<double> y;  // of the east-west streets, south to north
};

GridLines Lines(const StreetGraph& streets) {
  GridLines lines;
  std::set<double> xs;
  std::set<double> ys;
  for (const Eigen::Vector2d& node : streets.nodes) {
    xs.insert(node.x());
    ys.insert(node.y());
  }
  lines.x.assign(xs.begin(), xs.end());
  lines.y.assign(ys.begin(), ys.end());
  return lines;
}

// Point `p` at distance `s` along the polyline, with the segment index hint.
Eigen::Vector2d PointAt(const std::vector<Eigen::Vector2d>& polyline,
                        const std::vector<double>& cumulative, double s) {
  s = std::clamp(s, 0.0, cumulative.back());
  const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), s);
  const size_t i = std::min(static_cast<size_t>(it - cumulative.begin()), polyline.size() - 1);
  if (i == 0) return polyline.front();
  const double length = cumulative[i] - cumulative[i - 1];
  const double t = length > 0 ? (s - cumulative[i - 1]) / length : 0.0;
  return polyline[i - 1] + t * (polyline[i] - polyline[i - 1]);
}

}  // namespace

Rigid3d CamFromWorldLooking(const Eigen::Vector3d& centre, double heading_rad, double pitch_rad,
                            double roll_rad) {
  const Eigen::Vector3d z(std::cos(pitch_rad) * std::cos(heading_rad),
                          std::cos(pitch_rad) * std::sin(heading_rad), std::sin(pitch_rad));
  const Eigen::Vector3d x0(std::sin(heading_rad), -std::cos(heading_rad), 0.0);
  const Eigen::Vector3d y0 = z.cross(x0);
  const Eigen::Vector3d x = std::cos(roll_rad) * x0 + std::sin(roll_rad) * y0;
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d world_from_cam;
  world_from_cam << x, y, z;
  const Eigen::Quaterniond cam_from_world(world_from_cam.transpose());
  return {cam_from_world.normalized(), -(world_from_cam.transpose() * centre)};
}

std::vector<Eigen::Vector2d> VideoRoute(const StreetGraph& streets, const std::string& layout,
                                        double lane) {
  const GridLines lines = Lines(streets);
  const double x_min = lines.x.front();
  const double x_max = lines.x.back();
  std::vector<Eigen::Vector2d> route;
  // East-west streets, south to north: east on the south lane, U-turn, west
  // on the north lane, then right (north) along the westmost street.
  for (size_t j = 0; j < lines.y.size(); ++j) {
    const double y = lines.y[j];
    route.emplace_back(x_min + (j == 0 ? 0.0 : lane), y - lane);
    AppendArc({x_max, y}, lane, -M_PI / 2, M_PI / 2, route);
    if (j + 1 < lines.y.size()) {
      route.emplace_back(x_min + lane, y + lane);
    } else {
      // A single street ends a street's width before its west end, where
      // the camera (looking ahead and to the left) still sees facades.
      route.emplace_back(layout == "grid" ? x_min - lane : x_min + streets.street_width_m,
                         y + lane);
    }
  }
  if (layout != "grid") return route;
  // North-south streets, west to east: south on the west lane, U-turn, north
  // on the east lane, then right (east) along the northmost street.
  const double y_min = lines.y.front();
  const double y_max = lines.y.back();
  for (size_t i = 0; i < lines.x.size(); ++i) {
    const double x = lines.x[i];
    if (i > 0) route.emplace_back(x - lane, y_max - lane);
    AppendArc({x, y_min}, lane, M_PI, 2 * M_PI, route);
    route.emplace_back(x + lane, i + 1 < lines.x.size() ? y_max - lane : y_max);
  }
  return route;
}

std::vector<RouteSample> SampleRoute(const std::vector<Eigen::Vector2d>& polyline, int count,
                                     double speed_mps, double smoothing_m) {
  std::vector<double> cumulative(polyline.size(), 0.0);
  for (size_t i = 1; i < polyline.size(); ++i) {
    cumulative[i] = cumulative[i - 1] + (polyline[i] - polyline[i - 1]).norm();
  }
  const double total = cumulative.back();
  std::vector<RouteSample> samples;
  samples.reserve(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double s = total * k / std::max(1, count - 1);
    RouteSample sample;
    sample.position = PointAt(polyline, cumulative, s);
    const Eigen::Vector2d chord = PointAt(polyline, cumulative, s + smoothing_m) -
                                  PointAt(polyline, cumulative, s - smoothing_m);
    sample.travel_heading_rad = std::atan2(chord.y(), chord.x());
    sample.time_s = s / speed_mps;
    samples.push_back(sample);
  }
  return samples;
}

std::vector<TrackPoint> MakeTrack(const City& city, const TrackOptions& options, bool driving,
                                  Random& random) {
  const StreetGraph& streets = city.streets;
  const double offset = driving ? streets.street_width_m / 4 : city.profile.sidewalk_m;
  const double speed = driving ? options.driving_speed_mps : options.walking_speed_mps;
  int node = static_cast<int>(random.UniformInt(0, streets.nodes.size() - 1));
  int edge = -1;
  double along_m = 0.0;
  int target = node;
  auto choose_edge = [&](int at, int previous) {
    std::vector<int> choices = streets.EdgesAt(at);
    if (choices.size() > 1 && previous >= 0) {
      choices.erase(std::remove(choices.begin(), choices.end(), previous), choices.end());
    }
    edge = choices[static_cast<size_t>(random.UniformInt(0, choices.size() - 1))];
    const StreetGraph::Edge& e = streets.edges[static_cast<size_t>(edge)];
    node = at;
    target = e.from == at ? e.to : e.from;
    along_m = 0.0;
  };
  choose_edge(node, -1);
  std::vector<TrackPoint> track;
  double time_s = 0.0;
  for (int k = 0; k < options.reports; ++k) {
    if (k > 0) {
      const double dt = random.Uniform(options.interval_min_s, options.interval_max_s);
      time_s += dt;
      along_m += dt * speed * random.Uniform(0.9, 1.1);
      while (along_m > streets.EdgeLength(edge)) {
        const double rest = along_m - streets.EdgeLength(edge);
        choose_edge(target, edge);
        along_m = rest;
      }
    }
    const Eigen::Vector2d a = streets.nodes[static_cast<size_t>(node)];
    const Eigen::Vector2d b = streets.nodes[static_cast<size_t>(target)];
    const Eigen::Vector2d direction = (b - a).normalized();
    const Eigen::Vector2d right(direction.y(), -direction.x());
    TrackPoint point;
    point.position = a + along_m * direction + offset * right;
    point.heading_rad = std::atan2(direction.y(), direction.x());
    point.time_s = time_s;
    track.push_back(point);
  }
  return track;
}

}  // namespace bimodal
