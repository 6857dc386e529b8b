#pragma once
// Building the ContactSystem from the scene's `colliders` section
// (docs/scene-format.md, Colliders); the `contact` parameters are read with the
// rest of the scene (scene_format/scene_parser.cpp).
#include <memory>

#include "contact/penalty_contact_system.hpp"
#include "io/json_reader.hpp"

namespace impulse {

/// Builds the colliders listed under `colliders` (paths resolve relative to
/// `scene_dir`); errors name the collider's JSON path. Returns null for none.
std::shared_ptr<const PenaltyContactSystem> build_contact(const nlohmann::json& colliders,
                                                          const ContactParameters& params,
                                                          const std::filesystem::path& scene_file);

}  // namespace impulse
