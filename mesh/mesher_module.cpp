#include "mesh/mesher_module.hpp"

#include <dlfcn.h>

#include <atomic>
#include <mutex>

#include "io/install_layout.hpp"

namespace impulse {
namespace {

std::atomic<bool> loaded{false};

const MesherApi& load_module() {
  const std::filesystem::path file = mesher_module_file();
  if (file.empty()) throw MeshError("impulse's mesher: " + mesher_module_search_note());
  // RTLD_LOCAL: Gmsh's symbols stay out of the process's global scope.
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    throw MeshError("impulse's mesher " + file.string() + " could not be loaded: " + (why ? why : "unknown reason"));
  }
  using Entry = const MesherApi* (*)();
  const auto entry = reinterpret_cast<Entry>(::dlsym(handle, kMesherEntryPoint));
  const MesherApi* api = entry ? entry() : nullptr;
  if (api == nullptr || api->version != kMesherApiVersion || api->struct_size != int(sizeof(MesherApi)))
    throw MeshError("impulse's mesher " + file.string() +
                    " is from another build of impulse (rebuild it with this one, or set IMPULSE_MESHER)");
  loaded = true;
  return *api;  // the module stays loaded for the life of the process
}

}  // namespace

const MesherApi& mesher_module() {
  static std::mutex mutex;
  static const MesherApi* api = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (api == nullptr) api = &load_module();  // a failure is retried by the next call
  return *api;
}

bool mesher_module_loaded() { return loaded; }

}  // namespace impulse
