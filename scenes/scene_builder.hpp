#pragma once
// Turns a SceneSpec into the immutable Model and the initial State: loads or
// generates each body's mesh, applies its transform, material, pins, initial
// deformation and velocity.
#include "scene_format/scene_spec.hpp"

namespace impulse {

struct BuiltScene {
  SceneSpec spec;
  Model model;
  State initial;
  /// Per body: the energies it uses, e.g. {"neo_hookean"} or {"stvk_membrane", "discrete_shell_bending"}.
  std::vector<std::vector<std::string>> body_energies;
};

/// Throws SceneError naming the file and JSON path (bad meshes, empty pin
/// selections, inverted rest elements, ...).
BuiltScene build_scene(const SceneSpec& spec);
BuiltScene load_scene(const std::filesystem::path& file);

}  // namespace impulse
