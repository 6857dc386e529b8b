// libFuzzer target: the Gmsh MSH tet-mesh reader. Any input must either read
// or throw MeshError.
#include "fuzz/fuzz_input_file.hpp"
#include "scenes/tet_mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = impulse::fuzzing::write_input(data, size, ".msh");
  try {
    impulse::read_msh_tet_mesh(path);
  } catch (const impulse::MeshError&) {
  }
  return 0;
}
