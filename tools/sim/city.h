// The simulated city: a street graph (intersections and street segments) and
// the static scene along it: buildings with textured facades on the blocks
// between the streets, ground tiles on the streets, parked cars, poles and
// trees at the kerbs. Layouts: "street" (one street with buildings on both
// sides) and "grid" (blocks_east x blocks_north blocks with streets between
// and around them). The ENU origin is the centre of the street network.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/util/random.h"
#include "tools/sim/options.h"
#include "tools/sim/scene.h"
#include "tools/sim/textures.h"

namespace bimodal {

struct StreetGraph {
  struct Edge {
    int from = 0;
    int to = 0;
  };
  std::vector<Eigen::Vector2d> nodes;  // intersections and street ends, ENU metres
  std::vector<Edge> edges;             // street centrelines, undirected
  double street_width_m = 0.0;

  double EdgeLength(int edge) const;
  // Distance from `point` to the edge's centreline segment.
  double DistanceToEdge(int edge, const Eigen::Vector2d& point) const;
  // Edges meeting at `node`.
  std::vector<int> EdgesAt(int node) const;
};

// Something standing on the street that cameras and phones keep clear of.
struct Obstacle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
};

// Lateral offsets from a street's centreline (same on both sides).
struct StreetProfile {
  double parking_m = 0.0;   // centre of parked cars
  double kerb_m = 0.0;      // trees and poles
  double sidewalk_m = 0.0;  // where pedestrians walk
};
StreetProfile MakeStreetProfile(double street_width_m);

struct City {
  Scene scene;
  StreetGraph streets;
  Eigen::Vector2d area_min = Eigen::Vector2d::Zero();  // bounding box of all buildings
  Eigen::Vector2d area_max = Eigen::Vector2d::Zero();
  int facades = 0;  // building faces with a facade texture
  std::vector<Obstacle> obstacles;
  StreetProfile profile;

  // Whether a camera or phone at `position` keeps `clearance_m` from every
  // obstacle and stays on the streets (not inside a block).
  bool IsFree(const Eigen::Vector2d& position, double clearance_m) const;
};

// The street graph of the layout, centred on the origin.
StreetGraph MakeStreetGraph(const SceneOptions& options);

// Builds the whole static scene (textures with mipmaps included).
City MakeCity(const SceneOptions& options, const PhotoLibrary& photos, uint64_t seed);

// Appends an axis-free box (a car, a pole) standing on the ground: footprint
// centre, heading (radians from east, counter-clockwise) of its length axis,
// length, width and height; one texture per face kind. Returns the object id.
struct BoxTextures {
  int side = 0;
  int end = 0;
  int roof = -1;  // -1: no roof quad
};
void AddBox(const Eigen::Vector2d& centre, double heading_rad, double length_m, double width_m,
            double height_m, const BoxTextures& textures, SurfaceKind kind, int object_id,
            std::vector<TexturedQuad>& quads);

// A vertical quad facing `facing` (a horizontal unit vector pointing from the
// quad towards its viewer), standing on the ground at `base_centre`.
TexturedQuad UprightQuad(const Eigen::Vector2d& base_centre, const Eigen::Vector2d& facing,
                         double width_m, double height_m, double base_height_m, int texture,
                         SurfaceKind kind, int object_id);

}  // namespace bimodal
