# The _impulse Python extension, for the system Python that has PyTorch
# (Debian's python3-torch lives in /usr/bin/python3). Lands in build/python/.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python with torch")
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_impulse bindings/module.cpp)
target_include_directories(_impulse PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_impulse PRIVATE impulse::eval impulse::datagen impulse::scenes impulse::io impulse::neural impulse::contact impulse::sim)
set_target_properties(_impulse PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
add_dependencies(_impulse impulse-file-reader)  # the guarded readers run it (io/guarded_read.hpp)
