#include "contact/level_set_module.hpp"

#include <stdexcept>

#include "io/install_layout.hpp"
#include "io/module_loader.hpp"

namespace impulse {
namespace {

ModuleSlot<LevelSetApi>& slot() {
  static ModuleSlot<LevelSetApi> s;
  return s;
}

}  // namespace

const LevelSetApi& level_set_module() {
  return slot().get([]() -> const LevelSetApi& {
    return load_checked_module<LevelSetApi, std::runtime_error>(
        level_set_module_file(), level_set_module_search_note(),
        {"impulse's mesh level set", kLevelSetEntryPoint, kLevelSetApiVersion, "IMPULSE_LEVEL_SET"});
  });
}

bool level_set_module_loaded() { return slot().loaded(); }

}  // namespace impulse
