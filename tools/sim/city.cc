#include "tools/sim/city.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace bimodal {
namespace {

constexpr double kSideWallDepthM = 10.0;  // how far side walls reach back into a block
constexpr double kCarLengthM = 4.4;
constexpr double kCarWidthM = 1.8;
constexpr double kCarHeightM = 1.5;

struct Block {
  Eigen::Vector2d min;
  Eigen::Vector2d max;
};

// One side of a block: from `start` to `end`, facing the street along `normal`.
struct BlockSide {
  Eigen::Vector2d start;
  Eigen::Vector2d end;
  Eigen::Vector2d normal;
};

Eigen::Vector3d Lift(const Eigen::Vector2d& p, double z) { return {p.x(), p.y(), z}; }

// The viewer's right when looking along `forward` (horizontal).
Eigen::Vector2d RightOf(const Eigen::Vector2d& forward) { return {forward.y(), -forward.x()}; }

std::vector<Block> MakeBlocks(const SceneOptions& options, const StreetGraph& graph) {
  std::vector<Block> blocks;
  const double half = options.street_width_m / 2;
  if (options.layout == "street") {
    const double x = options.block_length_m / 2;
    blocks.push_back({{-x, half}, {x, half + options.block_depth_m}});
    blocks.push_back({{-x, -half - options.block_depth_m}, {x, -half}});
    return blocks;
  }
  const auto columns = static_cast<size_t>(options.blocks_east) + 1;
  for (size_t j = 0; j < static_cast<size_t>(options.blocks_north); ++j) {
    for (size_t i = 0; i < static_cast<size_t>(options.blocks_east); ++i) {
      const Eigen::Vector2d& low = graph.nodes[j * columns + i];
      const Eigen::Vector2d& high = graph.nodes[(j + 1) * columns + i + 1];
      blocks.push_back({low + Eigen::Vector2d(half, half), high - Eigen::Vector2d(half, half)});
    }
  }
  return blocks;
}

// The sides of a block that face a street. East and west sides are inset by
// the side-wall depth, so the buildings of the north and south sides turn the
// corners.
std::vector<BlockSide> StreetSides(const Block& block, bool north_south_streets) {
  const Eigen::Vector2d a = block.min;
  const Eigen::Vector2d b(block.max.x(), block.min.y());
  const Eigen::Vector2d c = block.max;
  const Eigen::Vector2d d(block.min.x(), block.max.y());
  std::vector<BlockSide> sides = {{a, b, {0, -1}}, {c, d, {0, 1}}};
  const Eigen::Vector2d inset(0, kSideWallDepthM);
  if (north_south_streets && block.max.y() - block.min.y() > 2 * kSideWallDepthM + 4) {
    sides.push_back({b + inset, c - inset, {1, 0}});
    sides.push_back({d - inset, a + inset, {-1, 0}});
  }
  return sides;
}

class CityBuilder {
 public:
  CityBuilder(const SceneOptions& options, const PhotoLibrary& photos, uint64_t seed)
      : options_(options), photos_(photos), random_(seed) {}

  int AddTexture(Texture texture) {
    city_.scene.textures.push_back(std::move(texture));
    return static_cast<int>(city_.scene.textures.size()) - 1;
  }

  int FacadeTexture(double width_m, double height_m, bool with_shop) {
    const int w = std::max(8, static_cast<int>(std::lround(width_m / options_.texel_size_m)));
    const int h = std::max(8, static_cast<int>(std::lround(height_m / options_.texel_size_m)));
    ++city_.facades;
    return AddTexture(MakeFacadeTexture(photos_, w, h, options_.texel_size_m, with_shop, random_));
  }

  // A wall from `left` to `right` (as seen from outside), `height` tall.
  void AddWall(const Eigen::Vector2d& left, const Eigen::Vector2d& right, double height,
               int texture, int object) {
    TexturedQuad quad;
    quad.corner = Lift(left, height);
    quad.u_axis = Lift(right - left, 0.0);
    quad.v_axis = {0, 0, -height};
    quad.texture = texture;
    quad.kind = SurfaceKind::kFacade;
    quad.object_id = object;
    city_.scene.quads.push_back(quad);
  }

  void AddBuildings(const BlockSide& side) {
    const Eigen::Vector2d along = (side.end - side.start).normalized();
    const double length = (side.end - side.start).norm();
    double s = 0.0;
    while (length - s > 1.0) {
      double width = random_.Uniform(options_.building_width_min_m, options_.building_width_max_m);
      if (length - s - width < options_.building_width_min_m) width = length - s;
      const double setback = random_.Uniform(0.0, options_.setback_max_m);
      const double height =
          random_.Uniform(options_.building_height_min_m, options_.building_height_max_m);
      const Eigen::Vector2d p0 = side.start + s * along - setback * side.normal;
      const Eigen::Vector2d p1 = p0 + width * along;
      const int object = next_object_++;
      // Seen from the street (looking along -normal), `along` points right
      // when the side runs clockwise, which StreetSides guarantees.
      const bool along_is_right = RightOf(-side.normal).dot(along) > 0;
      const Eigen::Vector2d& left = along_is_right ? p0 : p1;
      const Eigen::Vector2d& right = along_is_right ? p1 : p0;
      AddWall(left, right, height, FacadeTexture(width, height, random_.Uniform() < 0.4), object);
      // Side walls, seen where neighbours differ in height or setback and at
      // corners; the far ends reach back into the block.
      const Eigen::Vector2d back = -kSideWallDepthM * side.normal;
      const double depth_texel = std::max(options_.texel_size_m, 0.05);
      const int side_texture = AddTexture(MakeFacadeTexture(
          photos_, static_cast<int>(kSideWallDepthM / depth_texel),
          std::max(8, static_cast<int>(height / depth_texel)), depth_texel, false, random_));
      AddWall(right, right + back, height, side_texture, object);
      AddWall(left + back, left, height, side_texture, object);
      s += width;
    }
  }

  void AddGround() {
    const double w = city_.streets.street_width_m;
    std::array<int, 4> textures{};
    for (int& t : textures) t = AddTexture(MakeGroundTexture(256, 256, random_));
    auto add_tile = [&](const Eigen::Vector2d& start, const Eigen::Vector2d& along, double length) {
      const Eigen::Vector2d across = RightOf(along);
      TexturedQuad quad;
      quad.corner = Lift(start - across * (w / 2), 0.0);
      quad.u_axis = Lift(along * length, 0.0);
      quad.v_axis = Lift(across * w, 0.0);
      quad.texture = textures[static_cast<size_t>(random_.UniformInt(0, textures.size() - 1))];
      quad.kind = SurfaceKind::kGround;
      quad.object_id = next_object_++;
      city_.scene.quads.push_back(quad);
    };
    for (const Eigen::Vector2d& node : city_.streets.nodes) {
      add_tile(node - Eigen::Vector2d(w / 2, 0), {1, 0}, w);  // the intersection square
    }
    for (size_t e = 0; e < city_.streets.edges.size(); ++e) {
      const Eigen::Vector2d a =
          city_.streets.nodes[static_cast<size_t>(city_.streets.edges[e].from)];
      const Eigen::Vector2d b = city_.streets.nodes[static_cast<size_t>(city_.streets.edges[e].to)];
      const Eigen::Vector2d along = (b - a).normalized();
      const double length = (b - a).norm() - w;
      const int tiles = std::max(1, static_cast<int>(std::lround(length / w)));
      for (int t = 0; t < tiles; ++t) {
        add_tile(a + along * (w / 2 + t * length / tiles), along, length / tiles);
      }
    }
    // Beneath it all, 1 cm lower (so no pixel is a tie with a street tile),
    // one plane over the whole area and 100 m beyond: the gaps between
    // buildings and the ground towards the horizon are never sky.
    const Eigen::Vector2d low = city_.area_min - Eigen::Vector2d::Constant(100.0);
    const Eigen::Vector2d size = city_.area_max - city_.area_min + Eigen::Vector2d::Constant(200.0);
    TexturedQuad base;
    base.corner = Lift(low, -0.01);
    base.u_axis = Lift({size.x(), 0.0}, 0.0);
    base.v_axis = Lift({0.0, size.y()}, 0.0);
    base.texture = textures[0];
    base.kind = SurfaceKind::kGround;
    base.object_id = next_object_++;
    city_.scene.quads.push_back(base);
  }

  void AddCar(const Eigen::Vector2d& centre, double heading) {
    const cv::Scalar colour = RandomCarColour(random_);
    BoxTextures box;
    box.side = AddTexture(MakeCarTexture(CarFace::kSide, colour, random_));
    box.end = AddTexture(MakeCarTexture(CarFace::kEnd, colour, random_));
    box.roof = AddTexture(MakeCarTexture(CarFace::kRoof, colour, random_));
    AddBox(centre, heading, kCarLengthM, kCarWidthM, kCarHeightM, box, SurfaceKind::kCar,
           next_object_++, city_.scene.quads);
    city_.obstacles.push_back({centre, 0.5 * kCarLengthM + 0.2});
  }

  // Cars, poles and trees along one side of a street, never overlapping.
  void AddKerbObjects(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double side_sign) {
    const double w = city_.streets.street_width_m;
    const Eigen::Vector2d along = (b - a).normalized();
    const Eigen::Vector2d outward = -side_sign * RightOf(along);
    const double length = (b - a).norm() - w - 4.0;
    const double per_m =
        (options_.parked_cars_per_100m + options_.poles_per_100m + options_.trees_per_100m) / 100.0;
    if (per_m <= 0 || length <= 0) return;
    const double heading = std::atan2(along.y(), along.x());
    double s = random_.Uniform(0.0, 1.0 / per_m);
    while (s < length) {
      const double pick = random_.Uniform(0.0, per_m * 100.0);
      const Eigen::Vector2d base = a + along * (w / 2 + 2.0 + s);
      if (pick < options_.parked_cars_per_100m) {
        if (s + kCarLengthM > length) break;
        AddCar(base + along * (kCarLengthM / 2) + outward * city_.profile.parking_m, heading);
        s += kCarLengthM;
      } else if (pick < options_.parked_cars_per_100m + options_.poles_per_100m) {
        AddBox(base + outward * city_.profile.kerb_m, heading, 0.2, 0.2, 5.0,
               {pole_texture_, pole_texture_, -1}, SurfaceKind::kPole, next_object_++,
               city_.scene.quads);
        city_.obstacles.push_back({base + outward * city_.profile.kerb_m, 0.4});
      } else {
        const Eigen::Vector2d centre = base + outward * city_.profile.kerb_m;
        const int texture = AddTexture(MakeTreeTexture(random_));
        const int object = next_object_++;
        city_.scene.quads.push_back(
            UprightQuad(centre, outward, 2.6, 5.5, 0.0, texture, SurfaceKind::kTree, object));
        city_.scene.quads.push_back(
            UprightQuad(centre, along, 2.6, 5.5, 0.0, texture, SurfaceKind::kTree, object));
        city_.obstacles.push_back({centre, 1.4});
      }
      s += random_.Uniform(0.5, 2.0 / per_m);
    }
  }

  City Build() {
    city_.streets = MakeStreetGraph(options_);
    city_.profile = MakeStreetProfile(options_.street_width_m);
    city_.scene.origin = options_.origin;
    const std::vector<Block> blocks = MakeBlocks(options_, city_.streets);
    city_.area_min = blocks.front().min;
    city_.area_max = blocks.front().max;
    for (const Block& block : blocks) {
      city_.area_min = city_.area_min.cwiseMin(block.min);
      city_.area_max = city_.area_max.cwiseMax(block.max);
      for (const BlockSide& side : StreetSides(block, options_.layout == "grid")) {
        // One street (along y = 0): only the sides facing it are ever seen.
        if (options_.layout == "street" && side.normal.y() * side.start.y() > 0) continue;
        AddBuildings(side);
      }
    }
    if (options_.layout == "street") {
      // The street ends at T-junctions: buildings across each end close the
      // view, as a real street's do, so that the turn at the end sees
      // texture that links the two sides of the street.
      const double x = options_.block_length_m / 2 + options_.street_width_m;
      const double y = options_.street_width_m / 2 + options_.block_depth_m;
      AddBuildings({{x, y}, {x, -y}, {-1, 0}});
      AddBuildings({{-x, -y}, {-x, y}, {1, 0}});
      city_.area_min.x() = -x - kSideWallDepthM;
      city_.area_max.x() = x + kSideWallDepthM;
    } else {
      // The outer side of the perimeter streets is built up too, so that
      // the video never looks out of the city onto empty ground.
      Eigen::Vector2d low = city_.streets.nodes.front(), high = low;
      for (const Eigen::Vector2d& node : city_.streets.nodes) {
        low = low.cwiseMin(node), high = high.cwiseMax(node);
      }
      const double half = options_.street_width_m / 2;
      low -= Eigen::Vector2d(half, half);
      high += Eigen::Vector2d(half, half);
      AddBuildings({low, {high.x(), low.y()}, {0, 1}});
      AddBuildings({high, {low.x(), high.y()}, {0, -1}});
      AddBuildings({{low.x(), high.y()}, low, {1, 0}});
      AddBuildings({{high.x(), low.y()}, high, {-1, 0}});
      city_.area_min = low - Eigen::Vector2d::Constant(kSideWallDepthM);
      city_.area_max = high + Eigen::Vector2d::Constant(kSideWallDepthM);
    }
    AddGround();
    pole_texture_ = AddTexture(MakePoleTexture(random_));
    for (const StreetGraph::Edge& edge : city_.streets.edges) {
      const Eigen::Vector2d& a = city_.streets.nodes[static_cast<size_t>(edge.from)];
      const Eigen::Vector2d& b = city_.streets.nodes[static_cast<size_t>(edge.to)];
      AddKerbObjects(a, b, 1.0);
      AddKerbObjects(a, b, -1.0);
    }
    return std::move(city_);
  }

 private:
  const SceneOptions& options_;
  const PhotoLibrary& photos_;
  Random random_;
  City city_;
  int next_object_ = 0;
  int pole_texture_ = 0;
};

}  // namespace

double StreetGraph::EdgeLength(int edge) const {
  const Edge& e = edges[static_cast<size_t>(edge)];
  return (nodes[static_cast<size_t>(e.to)] - nodes[static_cast<size_t>(e.from)]).norm();
}

double StreetGraph::DistanceToEdge(int edge, const Eigen::Vector2d& point) const {
  const Edge& e = edges[static_cast<size_t>(edge)];
  const Eigen::Vector2d a = nodes[static_cast<size_t>(e.from)];
  const Eigen::Vector2d ab = nodes[static_cast<size_t>(e.to)] - a;
  const double t = std::clamp((point - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - point).norm();
}

std::vector<int> StreetGraph::EdgesAt(int node) const {
  std::vector<int> result;
  for (size_t e = 0; e < edges.size(); ++e) {
    if (edges[e].from == node || edges[e].to == node) result.push_back(static_cast<int>(e));
  }
  return result;
}

StreetProfile MakeStreetProfile(double street_width_m) {
  const double half = street_width_m / 2;
  return {half - 2.5, half - 1.1, half - 0.6};
}

bool City::IsFree(const Eigen::Vector2d& position, double clearance_m) const {
  for (const Obstacle& obstacle : obstacles) {
    if ((obstacle.centre - position).norm() < obstacle.radius_m + clearance_m) return false;
  }
  for (int edge = 0; edge < static_cast<int>(streets.edges.size()); ++edge) {
    if (streets.DistanceToEdge(edge, position) <= streets.street_width_m / 2 - clearance_m) {
      return true;
    }
  }
  return false;
}

StreetGraph MakeStreetGraph(const SceneOptions& options) {
  StreetGraph graph;
  graph.street_width_m = options.street_width_m;
  if (options.layout == "street") {
    graph.nodes = {{-options.block_length_m / 2, 0.0}, {options.block_length_m / 2, 0.0}};
    graph.edges = {{0, 1}};
    return graph;
  }
  const int columns = options.blocks_east + 1;
  const int rows = options.blocks_north + 1;
  const double dx = options.block_length_m + options.street_width_m;
  const double dy = options.block_depth_m + options.street_width_m;
  const Eigen::Vector2d centre(0.5 * options.blocks_east * dx, 0.5 * options.blocks_north * dy);
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i)
      graph.nodes.emplace_back(Eigen::Vector2d(i * dx, j * dy) - centre);
  }
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i) {
      const int node = j * columns + i;
      if (i + 1 < columns) graph.edges.push_back({node, node + 1});
      if (j + 1 < rows) graph.edges.push_back({node, node + columns});
    }
  }
  return graph;
}

City MakeCity(const SceneOptions& options, const PhotoLibrary& photos, uint64_t seed) {
  return CityBuilder(options, photos, seed).Build();
}

void AddBox(const Eigen::Vector2d& centre, double heading_rad, double length_m, double width_m,
            double height_m, const BoxTextures& textures, SurfaceKind kind, int object_id,
            std::vector<TexturedQuad>& quads) {
  const Eigen::Vector2d along(std::cos(heading_rad), std::sin(heading_rad));
  const Eigen::Vector2d across = RightOf(along);
  const double half_l = length_m / 2;
  const double half_w = width_m / 2;
  // Faces seen from outside: the outward normal and the face's half extent.
  const std::array<std::pair<Eigen::Vector2d, double>, 4> faces = {
      {{along, half_w}, {-along, half_w}, {across, half_l}, {-across, half_l}}};
  for (const auto& [normal, half_extent] : faces) {
    const bool is_end = std::abs(normal.dot(along)) > 0.5;
    const double offset = is_end ? half_l : half_w;
    quads.push_back(UprightQuad(centre + normal * offset, normal, 2 * half_extent, height_m, 0.0,
                                is_end ? textures.end : textures.side, kind, object_id));
  }
  if (textures.roof >= 0) {
    TexturedQuad roof;
    roof.corner = Lift(centre - along * half_l + across * half_w, height_m);
    roof.u_axis = Lift(along * length_m, 0.0);
    roof.v_axis = Lift(-across * width_m, 0.0);
    roof.texture = textures.roof;
    roof.kind = kind;
    roof.object_id = object_id;
    quads.push_back(roof);
  }
}

TexturedQuad UprightQuad(const Eigen::Vector2d& base_centre, const Eigen::Vector2d& facing,
                         double width_m, double height_m, double base_height_m, int texture,
                         SurfaceKind kind, int object_id) {
  const Eigen::Vector2d right = RightOf(-facing.normalized());
  TexturedQuad quad;
  quad.corner = Lift(base_centre - right * (width_m / 2), base_height_m + height_m);
  quad.u_axis = Lift(right * width_m, 0.0);
  quad.v_axis = {0, 0, -height_m};
  quad.texture = texture;
  quad.kind = kind;
  quad.object_id = object_id;
  return quad;
}

}  // namespace bimodal
