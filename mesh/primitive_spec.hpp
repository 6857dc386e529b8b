#pragma once
// What a scene asks the mesher for (docs/scene-format.md, "Meshes"): plain
// data, so that the scene format (scene_format/) describes a primitive without
// linking the mesher (mesh/mesh_generation.hpp makes it).
#include <string>

#include "sim/types.hpp"

namespace impulse {

/// Holes cut out of a sheet: `count` copies of `shape` ("star": five-pointed,
/// "circle", "square") of outer radius `radius` (m), on a grid centred on the
/// sheet (1 hole: the centre; 5: the centre and the four quadrant centres).
struct HoleSpec {
  std::string shape = "star";
  int count = 0;
  double radius = 0.1;
  double inner_ratio = 0.45;  ///< star: inner / outer radius
};

struct PrimitiveSpec {
  std::string kind;             ///< "box", "sphere", "torus", "sheet"
  Vec3 size = Vec3(1, 1, 1);    ///< box: edges (m); sheet: size.x() by size.z() in the x-z plane
  double radius = 0.5;          ///< sphere radius (m)
  double major_radius = 0.5;    ///< torus, about the y axis (m)
  double minor_radius = 0.15;   ///< torus tube radius (m)
  HoleSpec holes;               ///< sheet only
  double resolution = 0.0;      ///< target edge length (m); 0: use vertex_count
  int vertex_count = 0;         ///< target vertex count (within ~5%)
};

}  // namespace impulse
