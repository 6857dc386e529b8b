add_executable(impulse
  compare_command.cpp
  dataset_command.cpp
  info_command.cpp
  main.cpp
  process_times.cpp
  progress.cpp
  recover_command.cpp
  run_command.cpp
  validate_command.cpp
  weights_command.cpp
)
target_include_directories(impulse PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse PRIVATE impulse::eval impulse::datagen impulse::scenes impulse::io impulse::sim CLI11::CLI11)
# The program is built as impulse-main; `impulse` is its launcher
# (app/launcher_main.c: the heap on transparent huge pages), beside it.
set_target_properties(impulse PROPERTIES OUTPUT_NAME impulse-main)
add_executable(impulse-launcher launcher_main.c)
set_target_properties(impulse-launcher PROPERTIES OUTPUT_NAME impulse)
add_dependencies(impulse-launcher impulse)
# IMPULSE_VERSION: the project() version, the one place it is written.
target_compile_definitions(impulse PRIVATE IMPULSE_VERSION="impulse ${PROJECT_VERSION}"
                                          IMPULSE_PYTHON="/usr/bin/python3")

# impulse-file-reader: reads one untrusted file in a process of its own for the
# guarded readers (io/guarded_read.hpp); found beside the running program, or
# as io/install_layout.hpp says. Every target that reads files depends on it.
# Two programs from one source: impulse-file-reader for the HDF5 files links no
# Gmsh (whose ~140 libraries, bound at load, cost 0.2 s per start), and
# impulse-msh-reader for meshes. A target that depends on the reader gets both.
add_executable(impulse-file-reader file_reader_main.cpp)
target_include_directories(impulse-file-reader PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse-file-reader PRIVATE impulse::io)
add_executable(impulse-msh-reader file_reader_main.cpp)
target_include_directories(impulse-msh-reader PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(impulse-msh-reader PRIVATE IMPULSE_MSH_READER=1)
target_link_libraries(impulse-msh-reader PRIVATE impulse_meshing impulse::io)
add_dependencies(impulse-file-reader impulse-msh-reader)
add_dependencies(impulse impulse-file-reader)
