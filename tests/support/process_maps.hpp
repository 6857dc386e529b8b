#pragma once
// What this process has mapped (/proc/self/maps): for the tests that a heavy
// library (Gmsh, OpenVDB) is loaded only through its module, when first needed.
#include <string>

namespace impulse::testing {

/// Whether a file whose path contains `name` is mapped in this process.
bool mapped(const std::string& name);

}  // namespace impulse::testing
