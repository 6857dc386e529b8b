#include "mesh/mesher_module.hpp"

#include "io/install_layout.hpp"
#include "io/module_loader.hpp"

namespace impulse {
namespace {

ModuleSlot<MesherApi>& slot() {
  static ModuleSlot<MesherApi> s;
  return s;
}

}  // namespace

const MesherApi& mesher_module() {
  return slot().get([]() -> const MesherApi& {
    return load_checked_module<MesherApi, MeshError>(mesher_module_file(), mesher_module_search_note(),
                                                     {"impulse's mesher", kMesherEntryPoint, kMesherApiVersion,
                                                      "IMPULSE_MESHER"});
  });
}

bool mesher_module_loaded() { return slot().loaded(); }

}  // namespace impulse
