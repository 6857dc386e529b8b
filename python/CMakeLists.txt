# The _impulse Python extension, for the system Python that has PyTorch
# (Debian's python3-torch lives in /usr/bin/python3). Lands in build/python/.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python with torch")
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_impulse bindings/module.cpp)
target_include_directories(_impulse PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_impulse PRIVATE impulse::eval impulse::datagen impulse::scenes impulse::io impulse::neural impulse::contact impulse::sim)
set_target_properties(_impulse PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# _impulse_files: the file formats alone, without the simulator (no Gmsh, no
# assimp; the link rule in the top CMakeLists.txt); _impulse imports it.
pybind11_add_module(_impulse_files bindings/files_module.cpp)
target_include_directories(_impulse_files PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_impulse_files PRIVATE impulse::io)
set_target_properties(_impulse_files PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
foreach(module _impulse _impulse_files)
  add_dependencies(${module} impulse-file-reader)  # the guarded readers run it (io/guarded_read.hpp)
endforeach()
add_dependencies(_impulse _impulse_files)
