add_library(impulse_contact
  collider_motion.cpp
  contact_energies.cpp
  level_set_module.cpp
  mesh_level_set.cpp
  penalty_contact_system.cpp
  shapes.cpp
)
add_library(impulse::contact ALIAS impulse_contact)
target_include_directories(impulse_contact PUBLIC ${PROJECT_SOURCE_DIR})
# OpenVDB only through the level-set module (contact/level_set_module.hpp),
# which a process loads on its first mesh collider.
target_link_libraries(impulse_contact PUBLIC impulse::sim PRIVATE impulse::io ${CMAKE_DL_LIBS})

add_library(impulse_level_set MODULE openvdb_level_set.cpp)
target_include_directories(impulse_level_set PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_level_set PRIVATE Eigen3::Eigen impulse_openvdb)
set_target_properties(impulse_level_set PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Whatever links impulse_contact finds the module built.
add_dependencies(impulse_contact impulse_level_set)
