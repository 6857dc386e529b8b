# Evaluation: `impulse compare` (metrics, the converged reference, the
# optimality gap's step problem, the Pareto front).
add_library(impulse_eval
  comparison.cpp
  converged_reference.cpp
  pareto.cpp
  step_problem.cpp
)
add_library(impulse::eval ALIAS impulse_eval)
target_include_directories(impulse_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_eval PUBLIC impulse::scenes impulse::io impulse::sim impulse::constrained)
