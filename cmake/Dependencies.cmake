# Every dependency comes from Debian 12 packages (tools/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(BLAS REQUIRED)  # OpenBLAS through Debian's alternatives (libopenblas0-pthread)

# CHOLMOD (SuiteSparse 5.x in Debian 12 ships no CMake config).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(impulse_cholmod INTERFACE)
target_include_directories(impulse_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(impulse_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY})

# Ipopt (EPL) with MUMPS, for the ie-constrained stepper.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
add_library(impulse_ipopt INTERFACE)
target_link_libraries(impulse_ipopt INTERFACE PkgConfig::IPOPT)

# libxsmm (BSD-3): JIT-generated kernels for the networks' small products
# (neural/matrix_product.hpp). Debian ships it as static, position-independent libraries.
pkg_check_modules(LIBXSMM REQUIRED IMPORTED_TARGET libxsmm)

# Gmsh (GPL): MSH reading and primitive generation.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(impulse_gmsh INTERFACE)
target_include_directories(impulse_gmsh SYSTEM INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(impulse_gmsh INTERFACE ${GMSH_LIBRARY})

find_package(nlohmann_json 3 REQUIRED)
# Boost.Graph's reverse Cuthill-McKee order (header-only; libboost-dev), neural/vertex_order.hpp.
find_package(Boost 1.74 REQUIRED)
find_package(assimp REQUIRED)
# OpenVDB: Debian's FindOpenVDB.cmake drags in Boost components we do not use;
# the library and its headers are all we need.
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_library(OPENVDB_LIBRARY openvdb REQUIRED)
find_library(IMATH_LIBRARY NAMES Imath-3_1 Imath REQUIRED)
add_library(impulse_openvdb INTERFACE)
target_include_directories(impulse_openvdb SYSTEM INTERFACE ${OPENVDB_INCLUDE_DIR})
target_link_libraries(impulse_openvdb INTERFACE ${OPENVDB_LIBRARY} ${IMATH_LIBRARY} TBB::tbb)
find_package(HDF5 REQUIRED COMPONENTS C)
# impulse_hdf5: HDF5 for whatever links impulse::io. Programs (executables)
# take Debian's static archive, libhdf5_serial.a, and shared objects (the
# Python modules) the shared library. Debian's shared HDF5 needs libcurl and
# libcrypto for its remote-file (ROS3) driver, and with them about 30 more
# libraries, which the dynamic loader maps and relocates at every program's
# start: 13 ms of CPU and 450 page faults on the development host
# (docs/performance.md, "HDF5 linked statically, and malloc's blocks on its
# heaps"). impulse never uses that driver, so the archive's ROS3 objects are
# not linked, nor are libcurl and libcrypto. Each program holds one HDF5
# (nothing else in it links the shared one; tests/scenes/test_program_libraries.cpp).
# The Python modules keep the shared library, so that a process that imports
# h5py too holds one HDF5.
get_filename_component(hdf5_library_dir "${HDF5_C_LIBRARY_hdf5}" DIRECTORY)
find_library(HDF5_STATIC_LIBRARY NAMES libhdf5.a libhdf5_serial.a HINTS ${hdf5_library_dir} REQUIRED)
find_library(SZIP_LIBRARY NAMES sz REQUIRED)  # libaec's szip interface, which HDF5's filters use
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
add_library(impulse_hdf5 INTERFACE)
target_include_directories(impulse_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(impulse_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})
set(linking_a_program "$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>")
target_link_libraries(impulse_hdf5 INTERFACE
  "$<${linking_a_program}:${HDF5_STATIC_LIBRARY}>" "$<${linking_a_program}:${SZIP_LIBRARY}>"
  "$<${linking_a_program}:ZLIB::ZLIB>" "$<${linking_a_program}:Threads::Threads>"
  "$<$<NOT:${linking_a_program}>:hdf5::hdf5>")
# SHA-256 of the shipped files (io/shipped_checksums.hpp), from Nettle.
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
find_package(CLI11 CONFIG REQUIRED)

if(IMPULSE_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(IMPULSE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
