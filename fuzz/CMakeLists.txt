# libFuzzer targets (clang only; the "fuzz" CMake preset, run by tools/fuzz.sh).
foreach(target scene_parser msh_reader weights_reader dataset_reader)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${target} PRIVATE impulse::scenes)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
