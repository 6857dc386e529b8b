add_library(impulse_contact
  collider_motion.cpp
  contact_energies.cpp
  mesh_level_set.cpp
  penalty_contact_system.cpp
  shapes.cpp
)
add_library(impulse::contact ALIAS impulse_contact)
target_include_directories(impulse_contact PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_contact PUBLIC impulse::sim PRIVATE impulse_openvdb)
