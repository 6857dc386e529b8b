#pragma once
// A parsed and validated scene file (docs/scene-format.md), before any mesh is
// loaded. parse_scene() fills it; build_scene() turns it into a Model and the
// initial State.
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "contact/contact_energies.hpp"
#include "mesh/primitive_spec.hpp"
#include "sim/model.hpp"

namespace impulse {

struct MeshSpec {
  std::filesystem::path file;          ///< resolved relative to the scene file; empty for a primitive
  std::optional<PrimitiveSpec> primitive;
  double tet_size = 0.0;               ///< for a surface file given to a solid (m; 0 = from surface)
};

struct TransformSpec {
  Vec3 translation = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec3 scale = Vec3::Ones();
  /// x -> R (S x) + t
  Vec3 apply(const Vec3& x) const { return rotation * scale.cwiseProduct(x) + translation; }
};

/// A deformation that starts a body away from rest, about its rest centre c:
/// affine  x -> c + A (x - c);
/// twist   rotation about `axis` by rate * ((x - c) . axis) rad;
/// bend    the body is wrapped around an axis: points at distance s along `direction`
///         move onto a circular arc of curvature `curvature` (1/m) in the plane of
///         `direction` and `normal`;
/// fold    points beyond the plane (x - c) . normal = offset are mirrored through
///         it: a shell folds flat onto itself (dihedral angle pi along the
///         crease), a solid's elements beyond the plane are inverted.
struct DeformationSpec {
  std::string kind;  ///< "", "affine", "twist", "bend", "fold"
  Mat3 affine = Mat3::Identity();
  Vec3 axis = Vec3::UnitY();
  double rate = 0.0;
  Vec3 direction = Vec3::UnitX();
  Vec3 normal = Vec3::UnitY();
  double curvature = 0.0;
  double offset = 0.0;  ///< fold: the plane's distance from c along `normal` (m)
};

struct PinSpec {
  std::vector<int> vertices;             ///< explicit ids
  std::optional<std::pair<Vec3, Vec3>> box;  ///< vertices inside [min, max] (world, after transform)
  std::vector<Vec3> nearest;             ///< the vertex nearest each point
  PinMotion motion;
  std::string path;                      ///< JSON path, for messages
};

struct BodySpec {
  std::string name;
  BodyKind kind = BodyKind::Solid;
  MeshSpec mesh;
  TransformSpec transform;
  SolidMaterial solid;
  ShellMaterial shell;
  Vec3 linear_velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();  ///< about the body's centre of mass
  DeformationSpec deformation;
  std::vector<PinSpec> pins;
  std::string path;                      ///< "bodies[i]"
};

struct OutputSpec {
  std::string directory;  ///< relative to the working directory; empty = out/<scene name>
  int every = 1;          ///< record every k-th step
  bool obj = false;       ///< per-frame OBJ files
  bool ply = false;       ///< per-frame PLY files
};

struct SceneSpec {
  std::filesystem::path file;
  std::string name;         ///< file stem unless given
  std::string description;
  double dt = 1.0 / 60.0;
  int steps = 0;            ///< from time.steps or round(time.duration / dt)
  Vec3 gravity = Vec3(0, -9.81, 0);
  std::vector<BodySpec> bodies;
  nlohmann::json colliders = nlohmann::json::array();  ///< built by build_scene
  ContactParameters contact;
  std::string default_stepper = "ie";
  nlohmann::json stepper_options = nlohmann::json::object();  ///< name -> options
  OutputSpec output;
  nlohmann::json source;    ///< the scene JSON as read
};

/// Parses and validates a scene file. Throws SceneError naming the file and JSON path.
SceneSpec parse_scene_file(const std::filesystem::path& file);
SceneSpec parse_scene(const nlohmann::json& json, const std::filesystem::path& file);

}  // namespace impulse
