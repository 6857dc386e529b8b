#pragma once
// Parsing the scene's `colliders` and `contact` sections and building the
// ContactSystem (docs/scene-format.md, Colliders).
#include <memory>

#include "contact/penalty_contact_system.hpp"
#include "io/json_reader.hpp"

namespace impulse {

/// Parses contact parameters (`contact` object; absent: defaults).
ContactParameters parse_contact_parameters(std::optional<JsonObject> contact);

/// Builds the colliders listed under `colliders` (paths resolve relative to
/// `scene_dir`); errors name the collider's JSON path. Returns null for none.
std::shared_ptr<const PenaltyContactSystem> build_contact(const nlohmann::json& colliders,
                                                          const ContactParameters& params,
                                                          const std::filesystem::path& scene_file);

}  // namespace impulse
