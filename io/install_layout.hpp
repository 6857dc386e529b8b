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
#include <filesystem>

namespace impulse {

std::filesystem::path impulse_data_dir();
std::filesystem::path shipped_weights_dir();  ///< impulse_data_dir() / "assets/weights"
std::filesystem::path python_package_dir();   ///< impulse_data_dir() / "python"

}  // namespace impulse
