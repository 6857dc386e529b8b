cmake_minimum_required(VERSION 3.20)
project(impulse VERSION 0.1.0 LANGUAGES C CXX)

# Release with optimization unless the user asks otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(IMPULSE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(IMPULSE_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(IMPULSE_NATIVE "Optimize for the build machine (-march=native)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(IMPULSE_NATIVE)
  add_compile_options(-march=native)
endif()

include(cmake/Dependencies.cmake)

set(IMPULSE_ASSETS "${CMAKE_SOURCE_DIR}/assets" CACHE PATH "The project's own assets")

add_subdirectory(sim)
add_subdirectory(contact)
add_subdirectory(neural)
add_subdirectory(io)
add_subdirectory(mesh)
add_subdirectory(scene_format)
add_subdirectory(scenes)
add_subdirectory(datagen)
add_subdirectory(eval)
add_subdirectory(app)
# Everything that reads files (the scene builder, and through it every program
# and test) needs the file reader program built (io/guarded_read.hpp).
add_dependencies(impulse_scenes impulse-file-reader)

# The readers (the file formats and the scene format) do not link the mesher
# (cmake/LinkRule.cmake).
include(cmake/LinkRule.cmake)
foreach(reader impulse_io impulse_scene_format impulse-file-reader)
  impulse_forbid_links(${reader} FORBIDDEN impulse_gmsh impulse_mesh impulse_meshing assimp::assimp
                       FORBIDDEN_PATTERNS "libgmsh" "libassimp")
endforeach()
# The program and the libraries under it load Gmsh and assimp only through the
# mesher module, when they mesh (mesh/meshing.hpp).
foreach(user impulse impulse_scenes impulse_datagen)
  impulse_forbid_links(${user} FORBIDDEN impulse_gmsh impulse_meshing assimp::assimp
                       FORBIDDEN_PATTERNS "libgmsh" "libassimp")
endforeach()
# ... and OpenVDB only through the level-set module, on their first mesh
# collider (contact/level_set_module.hpp).
foreach(user impulse impulse_scenes impulse_datagen impulse_contact)
  impulse_forbid_links(${user} FORBIDDEN impulse_openvdb FORBIDDEN_PATTERNS "libopenvdb")
endforeach()
# ... and Ipopt only through the NLP-solver module, on their first
# `ie-constrained` step (sim/nlp_solver.hpp).
foreach(user impulse impulse_scenes impulse_datagen impulse_sim impulse_constrained)
  impulse_forbid_links(${user} FORBIDDEN impulse_ipopt FORBIDDEN_PATTERNS "libipopt")
endforeach()

option(IMPULSE_BUILD_PYTHON "Build the _impulse Python module" ON)
if(IMPULSE_BUILD_PYTHON)
  add_subdirectory(python)
  impulse_forbid_links(_impulse_files FORBIDDEN impulse_gmsh impulse_mesh impulse_meshing assimp::assimp
                       FORBIDDEN_PATTERNS "libgmsh" "libassimp")
  impulse_forbid_links(_impulse FORBIDDEN impulse_gmsh impulse_meshing assimp::assimp
                       FORBIDDEN_PATTERNS "libgmsh" "libassimp")
  impulse_forbid_links(_impulse FORBIDDEN impulse_openvdb FORBIDDEN_PATTERNS "libopenvdb")
  impulse_forbid_links(_impulse FORBIDDEN impulse_ipopt FORBIDDEN_PATTERNS "libipopt")
endif()

if(IMPULSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IMPULSE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# `cmake --install build --prefix P`: P/bin/impulse (and the file reader it
# runs, impulse-file-reader), and under P/share/impulse the
# shipped weights and meshes (assets/), the scenes, the Python package with its
# extension (python/, for PYTHONPATH) and the docs. The installed program finds
# them from its own location (io/install_layout.hpp).
install(TARGETS impulse impulse-launcher impulse-file-reader impulse-msh-reader RUNTIME DESTINATION bin)
install(TARGETS impulse_mesher impulse_level_set impulse_nlp_solver LIBRARY DESTINATION lib)  # found as <prefix>/lib (io/install_layout.hpp)
install(DIRECTORY assets/weights assets/meshes DESTINATION share/impulse/assets)
install(FILES assets/README.md DESTINATION share/impulse/assets)
install(DIRECTORY scenes/examples scenes/paper scenes/datasets DESTINATION share/impulse/scenes)
install(DIRECTORY python/impulse DESTINATION share/impulse/python PATTERN "__pycache__" EXCLUDE)
if(IMPULSE_BUILD_PYTHON)
  install(TARGETS _impulse _impulse_files LIBRARY DESTINATION share/impulse/python)
endif()
install(DIRECTORY docs/ DESTINATION share/doc/impulse)
install(FILES README.md LICENSE DESTINATION share/doc/impulse)

option(IMPULSE_BUILD_FUZZERS "Build the libFuzzer targets (clang; tools/fuzz.sh)" OFF)
if(IMPULSE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
