add_library(impulse_sim
  library_threads.cpp
  body_momentum.cpp
  cholmod_solver.cpp
  contact_system.cpp
  diagnostics.cpp
  dihedral_angle.cpp
  energy.cpp
  gravity_energy.cpp
  implicit_euler_stepper.cpp
  implicit_midpoint_stepper.cpp
  inertia_energy.cpp
  instance_id.cpp
  materials/discrete_shell_bending.cpp
  materials/neo_hookean.cpp
  materials/neo_hookean_eigensystem.cpp
  materials/stvk_membrane.cpp
  mesh_topology.cpp
  model.cpp
  model_builder.cpp
  momentum_step.cpp
  momentum_drift.cpp
  newton_solver.cpp
  nonnegative_qp.cpp
  line_search.cpp
  potential.cpp
  quasi_newton_solver.cpp
  quasi_newton_stepper.cpp
  rest_step_hessian.cpp
  step_potential.cpp
  stepper.cpp
  warnings.cpp
)
add_library(impulse::sim ALIAS impulse_sim)
target_include_directories(impulse_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_sim PUBLIC Eigen3::Eigen TBB::tbb PRIVATE impulse_cholmod ${CMAKE_DL_LIBS})

# `ie-constrained` (sim/constrained_implicit_euler_stepper.hpp) sits above
# impulse_io, whose module lookup finds its Ipopt module; Ipopt itself only
# in the module, impulse_nlp_solver.so (sim/nlp_solver.hpp), which a process
# opens on its first constrained step.
add_library(impulse_constrained constrained_implicit_euler_stepper.cpp nlp_solver_module.cpp)
add_library(impulse::constrained ALIAS impulse_constrained)
target_include_directories(impulse_constrained PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_constrained PUBLIC impulse::sim PRIVATE impulse::io ${CMAKE_DL_LIBS})
add_library(impulse_nlp_solver MODULE ipopt_nlp_solver.cpp)
target_include_directories(impulse_nlp_solver PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_nlp_solver PRIVATE impulse_ipopt)
set_target_properties(impulse_nlp_solver PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
add_dependencies(impulse_constrained impulse_nlp_solver)
