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
// The file reader program (impulse-file-reader, io/guarded_read.hpp) is, in
// this order: $IMPULSE_FILE_READER; the one beside the running program
// (<prefix>/bin, or build/bin for the impulse program, tests and benchmarks);
// <prefix>/bin for code loaded from <prefix>/share/impulse/python (the
// installed Python extension); the build tree's bin/ (compiled in).
#include <filesystem>
#include <string>

namespace impulse {

std::filesystem::path impulse_data_dir();
std::filesystem::path shipped_weights_dir();  ///< impulse_data_dir() / "assets/weights"
std::filesystem::path python_package_dir();   ///< impulse_data_dir() / "python"

/// The file reader program, or an empty path when none of the places holds one.
std::filesystem::path file_reader_program();
/// Where file_reader_program() looks, for an error message.
std::string file_reader_search_note();

}  // namespace impulse
