#include "tools/sim/shots.h"

#include <algorithm>
#include <cmath>

#include "tools/sim/paths.h"
#include "tools/sim/textures.h"

namespace bimodal {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// A point on the streets, away from obstacles, anywhere across the street.
Eigen::Vector2d RandomStreetPoint(const City& city, Random& random, int* edge_out) {
  const StreetGraph& streets = city.streets;
  double total = 0.0;
  for (size_t e = 0; e < streets.edges.size(); ++e)
    total += streets.EdgeLength(static_cast<int>(e));
  for (int attempt = 0;; ++attempt) {
    double pick = random.Uniform(0.0, total);
    size_t edge = 0;
    while (edge + 1 < streets.edges.size() && pick > streets.EdgeLength(static_cast<int>(edge))) {
      pick -= streets.EdgeLength(static_cast<int>(edge));
      ++edge;
    }
    const Eigen::Vector2d a = streets.nodes[static_cast<size_t>(streets.edges[edge].from)];
    const Eigen::Vector2d b = streets.nodes[static_cast<size_t>(streets.edges[edge].to)];
    const Eigen::Vector2d along = (b - a).normalized();
    const Eigen::Vector2d across(-along.y(), along.x());
    const double half = streets.street_width_m / 2 - 1.0;
    Eigen::Vector2d point = a + pick * along + random.Uniform(-half, half) * across;
    *edge_out = static_cast<int>(edge);
    if (city.IsFree(point, 0.6) || attempt > 200) return point;
  }
}

// The share of a 8 x 6 grid of rays through the image that hit a facade at
// least `min_distance_m` away.
double FacadeShare(const City& city, const Camera& camera, const Rigid3d& cam_from_world,
                   double min_distance_m) {
  const Eigen::Vector3d centre = CameraCenterInWorld(cam_from_world);
  const Eigen::Quaterniond world_from_cam = cam_from_world.rotation.inverse();
  int hits = 0;
  int rays = 0;
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector2d pixel((i + 0.5) * camera.width / 8, (j + 0.5) * camera.height / 6);
      const Eigen::Vector3d direction = world_from_cam * camera.PixelToBearing(pixel);
      const std::optional<RayHit> hit = CastRay(city.scene, centre, direction);
      ++rays;
      if (hit && hit->distance >= min_distance_m &&
          city.scene.quads[static_cast<size_t>(hit->quad)].kind == SurfaceKind::kFacade) {
        ++hits;
      }
    }
  }
  return static_cast<double>(hits) / rays;
}

Camera Zoomed(const Camera& base, double zoom) {
  Camera camera = base;
  camera.fx *= zoom;
  camera.fy *= zoom;
  return camera;
}

Camera QuarterSize(const Camera& camera) {
  Camera small = camera;
  small.width = std::max(8, camera.width / 4);
  small.height = std::max(8, camera.height / 4);
  const double sx = static_cast<double>(small.width) / camera.width;
  const double sy = static_cast<double>(small.height) / camera.height;
  small.fx *= sx;
  small.fy *= sy;
  small.cx = (camera.cx + 0.5) * sx - 0.5;
  small.cy = (camera.cy + 0.5) * sy - 0.5;
  return small;
}

// The street a phone at `point` stands in (the nearest centreline).
int NearestEdge(const StreetGraph& streets, const Eigen::Vector2d& point) {
  int best = 0;
  for (int e = 1; e < static_cast<int>(streets.edges.size()); ++e) {
    if (streets.DistanceToEdge(e, point) < streets.DistanceToEdge(best, point)) best = e;
  }
  return best;
}

}  // namespace

ShotPose SampleShotPose(const City& city, const ShotOptions& options, const Camera& base_camera,
                        const std::optional<Eigen::Vector2d>& position, Random& random) {
  ShotPose best;
  best.facade_share = -1.0;
  // A track's phone stands where it stands: its street is found once.
  const int track_edge = position ? NearestEdge(city.streets, *position) : 0;
  for (int attempt = 0; attempt < 50; ++attempt) {
    int edge = track_edge;
    Eigen::Vector2d where;
    if (position) {
      where = *position;
    } else {
      where = RandomStreetPoint(city, random, &edge);
    }
    // Look at one of the two facade rows of the street.
    const StreetGraph::Edge& e = city.streets.edges[static_cast<size_t>(edge)];
    const Eigen::Vector2d along = (city.streets.nodes[static_cast<size_t>(e.to)] -
                                   city.streets.nodes[static_cast<size_t>(e.from)])
                                      .normalized();
    const Eigen::Vector2d normal =
        (random.Uniform() < 0.5 ? 1.0 : -1.0) * Eigen::Vector2d(-along.y(), along.x());
    const double heading =
        std::atan2(normal.y(), normal.x()) +
        random.Uniform(-options.yaw_spread_deg, options.yaw_spread_deg) * kDegToRad;
    const double pitch = random.Uniform(-2.0, 12.0) * kDegToRad;
    const double roll = random.Normal(0.0, 2.0) * kDegToRad;
    const double height = random.Uniform(options.height_min_m, options.height_max_m);
    ShotPose pose;
    pose.zoom = random.Uniform(1.0, options.zoom_max);
    pose.camera = Zoomed(base_camera, pose.zoom);
    pose.cam_from_world = CamFromWorldLooking({where.x(), where.y(), height}, heading, pitch, roll);
    pose.facade_share =
        FacadeShare(city, pose.camera, pose.cam_from_world, options.min_facade_distance_m);
    if (pose.facade_share > best.facade_share) best = pose;
    if (pose.facade_share >= options.min_facade_share) break;
  }
  return best;
}

OccluderTextures AddOccluderTextures(Scene& scene, Random& random) {
  OccluderTextures textures;
  auto add = [&scene](Texture texture) {
    scene.textures.push_back(std::move(texture));
    return static_cast<int>(scene.textures.size()) - 1;
  };
  for (int i = 0; i < 24; ++i) textures.people.push_back(add(MakePersonTexture(random)));
  for (int i = 0; i < 8; ++i) {
    const cv::Scalar colour = RandomCarColour(random);
    BoxTextures box;
    box.side = add(MakeCarTexture(CarFace::kSide, colour, random));
    box.end = add(MakeCarTexture(CarFace::kEnd, colour, random));
    box.roof = add(MakeCarTexture(CarFace::kRoof, colour, random));
    textures.vehicles.push_back(box);
  }
  return textures;
}

double OccludedFraction(const RenderedView& view, int first_extra) {
  const cv::Mat extra = view.surface >= first_extra;
  return static_cast<double>(cv::countNonZero(extra)) / (view.surface.rows * view.surface.cols);
}

std::vector<TexturedQuad> PlaceOccluders(const City& city, const OccluderTextures& textures,
                                         const ShotPose& pose, const ShotOptions& options,
                                         Random& random) {
  const Eigen::Vector3d centre = CameraCenterInWorld(pose.cam_from_world);
  const Eigen::Vector3d forward = pose.cam_from_world.rotation.inverse() * Eigen::Vector3d::UnitZ();
  const double view_heading = std::atan2(forward.y(), forward.x());
  const double half_fov = std::atan(0.5 * pose.camera.width / pose.camera.fx);
  const Camera small = QuarterSize(pose.camera);
  const int first_extra = static_cast<int>(city.scene.quads.size());
  const double target = 0.5 * (options.occluded_fraction_min + options.occluded_fraction_max);
  std::vector<TexturedQuad> best;
  double best_miss = 1e9;
  for (int attempt = 0; attempt < 20; ++attempt) {
    std::vector<TexturedQuad> quads;
    // Up to 4 people 1.5 to 7 m away; more and nearer when heavy occlusion
    // is asked for (a person covers the image above its centre only when
    // nearer than about 2 m). The default minimum of 0.1 keeps 4, 1.5 and 7.
    const double heavier = std::max(0.0, options.occluded_fraction_min - 0.1);
    const int max_people = 4 + static_cast<int>(20.0 * heavier);
    const double min_distance = std::max(0.8, 1.5 - 2.0 * heavier);
    const double max_distance = std::max(3.0, 7.0 - 8.0 * heavier);
    const int people = static_cast<int>(random.UniformInt(1, max_people));
    const int object = 1 << 24;  // ids of occluders, apart from the scene's
    for (int p = 0; p < people; ++p) {
      const double angle = view_heading + random.Uniform(-0.8, 0.8) * half_fov;
      const double distance = random.Uniform(min_distance, max_distance);
      const Eigen::Vector2d base =
          centre.head<2>() + distance * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const Eigen::Vector2d facing = (centre.head<2>() - base).normalized();
      const int texture =
          textures.people[static_cast<size_t>(random.UniformInt(0, textures.people.size() - 1))];
      quads.push_back(UprightQuad(base, facing, random.Uniform(0.55, 0.7), random.Uniform(1.6, 1.9),
                                  0.0, texture, SurfaceKind::kPerson, object + p));
    }
    if (random.Uniform() < 0.4) {  // a passing car across the view
      const double distance = random.Uniform(4.0, 10.0);
      const double angle = view_heading + random.Uniform(-0.5, 0.5) * half_fov;
      const Eigen::Vector2d base =
          centre.head<2>() + distance * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const BoxTextures& box =
          textures
              .vehicles[static_cast<size_t>(random.UniformInt(0, textures.vehicles.size() - 1))];
      AddBox(base, view_heading + M_PI / 2 + random.Uniform(-0.3, 0.3), 4.4, 1.8, 1.5, box,
             SurfaceKind::kVehicle, object + 100, quads);
    }
    RenderOptions quick;
    const double fraction = OccludedFraction(
        Render(city.scene, small, pose.cam_from_world, quick, &quads), first_extra);
    const double miss =
        fraction < options.occluded_fraction_min   ? options.occluded_fraction_min - fraction
        : fraction > options.occluded_fraction_max ? fraction - options.occluded_fraction_max
                                                   : 0.0;
    if (miss < best_miss || (miss == 0.0 && std::abs(fraction - target) < 0.05)) {
      best_miss = miss;
      best = quads;
    }
    if (miss == 0.0) break;
  }
  return best;
}

}  // namespace bimodal
