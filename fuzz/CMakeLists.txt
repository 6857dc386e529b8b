# libFuzzer targets (clang only; the "fuzz" CMake preset, run by tools/fuzz.sh).
# Each links the one library its reader lives in: the dataset and weights readers
# are impulse::io (no Gmsh, no assimp: cmake/LinkRule.cmake), the .msh reader is
# impulse::mesh (it reads through Gmsh), the scene parser impulse::scene_format
# (no Gmsh either). The
# readers are fuzzed as impulse runs them: through impulse-file-reader (built
# with the same sanitizers), whose crash must become the reader's error.
set(fuzz_library_dataset_reader impulse::io)
set(fuzz_library_weights_reader impulse::io)
set(fuzz_library_msh_reader impulse::mesh)
set(fuzz_library_scene_parser impulse::scene_format)
foreach(target scene_parser msh_reader weights_reader dataset_reader)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${target} PRIVATE ${fuzz_library_${target}})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(fuzz_${target} impulse-file-reader)  # the guarded readers run it (io/guarded_read.hpp)
endforeach()
