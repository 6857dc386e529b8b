#pragma once
// The mesh level-set module: the OpenVDB code of contact/mesh_level_set.hpp in
// a shared object of its own, impulse_level_set.so, that a process loads
// (dlopen) the first time it builds a mesh collider. Binding OpenVDB and the
// libraries under it (Blosc, Boost.Iostreams, log4cplus, Imath) took about
// 38 ms at every process start (a program that links only libopenvdb: 42 ms
// against 4.5 ms; docs/performance.md, "OpenVDB as a module"), also in the
// processes that have no mesh collider. The module is found as
// io/install_layout.hpp says (level_set_module_file); like the mesher module
// (mesh/mesher_module.hpp) it is built with its callers from one tree, so the
// table passes C++ types, and a module of another build is refused.
#include <memory>

#include "contact/mesh_level_set.hpp"

namespace impulse {

struct LevelSetApi {
  int version;      ///< kLevelSetApiVersion of the build that made the module
  int struct_size;  ///< sizeof(LevelSetApi) there
  /// The narrow-band level set of a surface make_mesh_level_set has checked.
  std::unique_ptr<Shape> (*build)(const Positions& vertices, const TriList& triangles,
                                  const LevelSetOptions& options);
};

inline constexpr int kLevelSetApiVersion = 1;

/// The module's entry point: `extern "C" const LevelSetApi* impulse_level_set_api()`.
inline constexpr const char* kLevelSetEntryPoint = "impulse_level_set_api";

/// The loaded module's table, loading it on the first call (thread-safe).
/// Throws std::runtime_error saying where the module was looked for, or why
/// it could not be loaded.
const LevelSetApi& level_set_module();

/// Whether this process has loaded the module (for the tests).
bool level_set_module_loaded();

}  // namespace impulse
