#pragma once
// Rolls a scene file out with a stepper chosen by name (the scene's own stepper
// options, the shipped weights by default), as `impulse run` does, keeping every
// state in memory for the outcome checks of tests/scenes/test_paper_scenes.cpp.
#include <filesystem>
#include <string>
#include <vector>

#include "scenes/scene_builder.hpp"

namespace impulse::testing {

struct SceneRollout {
  BuiltScene scene;
  std::vector<State> states;  ///< states[0] is the initial state; one per step after it
  int first_vertex = 0, vertex_end = 0;  ///< body 0's vertex range

  Vec3 com(size_t k) const;
  Vec3 linear_momentum(size_t k) const;
  Vec3 angular_momentum(size_t k) const;  ///< about the centre of mass
  double kinetic(size_t k) const;
  /// Deepest penetration of any vertex into any collider at state k (m, >= 0).
  double penetration(size_t k) const;
};

/// `steps` <= 0: the scene's own number of steps.
SceneRollout roll_out(const std::filesystem::path& scene_file, const std::string& stepper, int steps = 0);

}  // namespace impulse::testing
