#pragma once
// Opening one of impulse's own shared modules (the mesher, the mesh level
// set): objects that carry a heavy library (Gmsh, OpenVDB) so that a process
// binds it only when it first needs it. Each module exports
// `extern "C" const T* <entry>()`, a table of function pointers whose first two
// fields are `int version` and `int struct_size`; the caller checks both
// against its own build (both sides pass C++ types, so they must be one build).
#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>

namespace impulse {

/// dlopen(file, RTLD_NOW | RTLD_LOCAL) (the module's libraries stay out of the
/// process's global scope) and the table its `entry` returns; the module stays
/// loaded for the life of the process. Null with *why set to dlerror's reason
/// where the file cannot be opened; null with *why untouched where it opens
/// but has no `entry` (or the entry returns null).
const void* load_module_table(const std::filesystem::path& file, const char* entry, std::string* why);

/// What a module is called in errors, where it was looked for, and the
/// variable that names it instead.
struct ModuleSpec {
  std::string what;         ///< e.g. "impulse's mesher"
  const char* entry;        ///< the entry point's name
  int version;              ///< the table's version in this build
  const char* environment;  ///< e.g. "IMPULSE_MESHER"
};

/// The checked table of `file` (empty: not found; `search_note` says where it
/// was looked for). Throws Error naming the file and the reason.
template <class T, class Error>
const T& load_checked_module(const std::filesystem::path& file, const std::string& search_note,
                             const ModuleSpec& spec) {
  if (file.empty()) throw Error(spec.what + ": " + search_note);
  std::string why;
  const auto* table = static_cast<const T*>(load_module_table(file, spec.entry, &why));
  if (table == nullptr && !why.empty())
    throw Error(spec.what + " " + file.string() + " could not be loaded: " + why);
  if (table == nullptr || table->version != spec.version || table->struct_size != int(sizeof(T)))
    throw Error(spec.what + " " + file.string() + " is from another build of impulse (rebuild it with this one, or set " +
                spec.environment + ")");
  return *table;
}

/// A module's table, loaded by the first get() (thread-safe; a failed load
/// throws and is retried by the next call).
template <class T>
class ModuleSlot {
 public:
  template <class Load>
  const T& get(Load load) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (table_.load() == nullptr) table_ = &load();
    return *table_.load();
  }
  bool loaded() const { return table_.load() != nullptr; }

 private:
  std::mutex mutex_;
  std::atomic<const T*> table_{nullptr};
};

}  // namespace impulse
