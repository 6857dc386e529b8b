// libFuzzer target: the scene parser (JSON syntax, nesting guard, every key's
// type and range check). Any input must either parse or throw SceneError; any
// other exception, crash or sanitizer report is a bug. Meshes are not built
// (that is Gmsh's work, fuzzed through fuzz_msh_reader).
#include "fuzz/fuzz_input_file.hpp"
#include "io/json_reader.hpp"
#include "scene_format/scene_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return impulse::fuzzing::read_expecting<impulse::SceneError>(data, size, ".json", [](const auto& p) { impulse::parse_scene_file(p); });
}
