#pragma once
// Where impulse finds its own files: the shipped weights (assets/weights, the
// network steppers' defaults) and the Python package (python/, which `impulse
// compare` runs for its figures and report).
//
// The data directory is, in this order:
//   1. $IMPULSE_DATA_DIR, when set;
//   2. <prefix>/share/impulse when the running program is <prefix>/bin/impulse
//      and that directory exists (`cmake --install build --prefix <prefix>`);
//   3. the source tree the program was built from (compiled in).
// Both layouts hold assets/weights and python/ under it.
//
// The file reader programs (io/guarded_read.hpp) are impulse-file-reader for
// the HDF5 files (trajectory, dataset, weights) and impulse-msh-reader for
// Gmsh meshes: two programs, so that a weights file is not read by a process
// that first loads Gmsh and the ~140 libraries it brings, each bound at load
// (BIND_NOW), 0.2 s of start-up (docs/robustness.md, "Guarded reads"). Each is, in
// this order: $IMPULSE_FILE_READER (one program for every kind); the one
// beside the running program (<prefix>/bin, or build/bin for the impulse
// program, tests and benchmarks); <prefix>/bin for code loaded from
// <prefix>/share/impulse/python (the installed Python extension); the build
// tree's bin/ (compiled in).
#include <filesystem>
#include <string>

namespace impulse {

std::filesystem::path impulse_data_dir();
std::filesystem::path shipped_weights_dir();  ///< impulse_data_dir() / "assets/weights"
std::filesystem::path python_package_dir();   ///< impulse_data_dir() / "python"

/// The reader program for files of `kind` ("trajectory", "dataset", "weights",
/// "msh"), or an empty path when none of the places holds one.
std::filesystem::path file_reader_program(const std::string& kind);
/// Where file_reader_program(kind) looks, for an error message.
std::string file_reader_search_note(const std::string& kind);

/// The mesher module (mesh/mesher_module.hpp), impulse_mesher.so, or an empty
/// path when none of the places holds one. In this order: $IMPULSE_MESHER;
/// <dir>/../lib/impulse_mesher.so beside the running program (<prefix>/bin
/// and <prefix>/lib installed, build/bin and build/lib in the build tree); the
/// same beside the loaded Python extension (build/python, or
/// <prefix>/share/impulse/python -> <prefix>/lib); the build tree's lib/
/// (compiled in).
std::filesystem::path mesher_module_file();
/// Where mesher_module_file() looks, for an error message.
std::string mesher_module_search_note();
/// The NLP-solver module (sim/nlp_solver.hpp), impulse_nlp_solver.so, looked
/// for in the same places ($IMPULSE_NLP_SOLVER first).
std::filesystem::path nlp_solver_module_file();
std::string nlp_solver_module_search_note();

/// The mesh level-set module (contact/level_set_module.hpp),
/// impulse_level_set.so, looked for in the same places ($IMPULSE_LEVEL_SET first).
std::filesystem::path level_set_module_file();
std::string level_set_module_search_note();

}  // namespace impulse
