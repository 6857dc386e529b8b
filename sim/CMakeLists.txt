add_library(impulse_sim
  library_threads.cpp
  body_momentum.cpp
  cholmod_solver.cpp
  constrained_implicit_euler_stepper.cpp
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
target_link_libraries(impulse_sim PUBLIC Eigen3::Eigen TBB::tbb PRIVATE impulse_cholmod impulse_ipopt ${CMAKE_DL_LIBS})
