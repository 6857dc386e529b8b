#include "io/module_loader.hpp"

#include <dlfcn.h>

namespace impulse {

const void* load_module_table(const std::filesystem::path& file, const char* entry, std::string* why) {
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* reason = ::dlerror();
    *why = reason ? reason : "unknown reason";
    return nullptr;
  }
  using Entry = const void* (*)();
  const auto function = reinterpret_cast<Entry>(::dlsym(handle, entry));
  return function ? function() : nullptr;
}

}  // namespace impulse
