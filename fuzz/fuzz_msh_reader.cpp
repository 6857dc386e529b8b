// libFuzzer target: the Gmsh MSH tet-mesh reader. Any input must either read
// or throw MeshError.
#include "fuzz/fuzz_input_file.hpp"
#include "mesh/tet_mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return impulse::fuzzing::read_expecting<impulse::MeshError>(data, size, ".msh", [](const auto& p) { impulse::read_msh_tet_mesh(p); });
}
