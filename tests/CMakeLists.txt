include(GoogleTest)

add_library(impulse_test_support
  support/cli_runner.cpp
  support/energy_cases.cpp
  support/process_maps.cpp
  support/temp_files.cpp
  support/test_meshes.cpp
)
target_include_directories(impulse_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_test_support PUBLIC impulse::sim impulse::io impulse::mesh impulse::scenes impulse::datagen impulse::eval GTest::gtest)

# One executable per source folder; tests mirror the source tree.
add_executable(test_sim
  sim/test_bending_projection.cpp
  sim/test_energy_derivatives.cpp
  sim/test_energy_invariants.cpp
  sim/test_hard_starts.cpp
  sim/test_implicit_euler.cpp
  sim/test_huge_pages.cpp
  sim/test_implicit_midpoint.cpp
  sim/test_library_threads.cpp
  sim/test_mesh_topology.cpp
  sim/test_spd_projection.cpp
  sim/test_neo_hookean_eigensystem.cpp
  sim/test_nonnegative_qp.cpp
  sim/test_deformation_gradient.cpp
  sim/test_quasi_newton.cpp
  sim/test_model_builder.cpp
  sim/test_pins.cpp
  sim/test_reference_start_corpus.cpp
)
target_link_libraries(test_sim PRIVATE impulse_test_support GTest::gtest_main)
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# The scene format linked alone (no test support, which links the mesher).
add_executable(test_scene_format scene_format/test_scene_format_alone.cpp)
target_link_libraries(test_scene_format PRIVATE impulse::scene_format GTest::gtest_main)
target_compile_definitions(test_scene_format PRIVATE IMPULSE_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
impulse_forbid_links(test_scene_format FORBIDDEN impulse_gmsh impulse_mesh assimp::assimp
                     FORBIDDEN_PATTERNS "libgmsh" "libassimp")
gtest_discover_tests(test_scene_format DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

add_executable(test_scenes
  scenes/test_compare_settings.cpp
  scenes/test_datasets.cpp
  scenes/test_guarded_read.cpp
  scenes/test_mesh_cache.cpp
  scenes/test_meshes.cpp
  scenes/test_mesher_module.cpp
  scenes/test_paper_scene_ranges.cpp
  scenes/test_program_libraries.cpp
  scenes/test_scene_validation.cpp
  scenes/test_stepper_factory.cpp
  scenes/test_trajectory_file.cpp
)
target_link_libraries(test_scenes PRIVATE impulse_test_support GTest::gtest_main impulse_hdf5)
target_compile_definitions(test_scenes PRIVATE IMPULSE_ASSETS_DIR="${IMPULSE_ASSETS}"
                                               IMPULSE_PAPER_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes/paper"
                                               IMPULSE_BIN="$<TARGET_FILE:impulse-launcher>"
                                               IMPULSE_MAIN_PROGRAM="$<TARGET_FILE:impulse>"
                                               IMPULSE_FILE_READER_PROGRAM="$<TARGET_FILE:impulse-file-reader>")
add_dependencies(test_scenes impulse-launcher)
gtest_discover_tests(test_scenes DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")


add_executable(test_app
  app/test_bad_input.cpp
  app/test_cli.cpp
)
target_link_libraries(test_app PRIVATE impulse_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_app PRIVATE IMPULSE_BIN="$<TARGET_FILE:impulse-launcher>"
                                           IMPULSE_EXPECTED_VERSION="impulse ${PROJECT_VERSION}"
                                           IMPULSE_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes/examples"
                                           IMPULSE_PAPER_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes/paper"
                                           IMPULSE_BAD_INPUT_DIR="${PROJECT_SOURCE_DIR}/tests/data/bad")
add_dependencies(test_app impulse-launcher)
gtest_discover_tests(test_app DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

add_executable(test_contact
  contact/test_colliders.cpp
  contact/test_contact_derivatives.cpp
  contact/test_contact_scenes.cpp
  contact/test_level_set_module.cpp
  contact/test_momentum_step_contact.cpp
)
target_link_libraries(test_contact PRIVATE impulse_test_support impulse::contact GTest::gtest_main)
target_compile_definitions(test_contact PRIVATE IMPULSE_ASSETS_DIR="${IMPULSE_ASSETS}")
gtest_discover_tests(test_contact DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

add_executable(test_neural
  neural/test_bf16.cpp
  neural/test_contact_compliance.cpp
  neural/test_contact_impulse_spread.cpp
  neural/test_hinge_batch.cpp
  neural/test_impulse_assembly.cpp
  neural/test_message_blocks.cpp
  neural/test_model_caches.cpp
  neural/test_momentum_conservation.cpp
  neural/test_network_line_search.cpp
  neural/test_neural_geometry.cpp
  neural/test_neural_steppers.cpp
  neural/test_refinement.cpp
  neural/test_rest_input_test.cpp
  neural/test_skip_at_rest.cpp
  neural/test_step_phases.cpp
  neural/test_vertex_order.cpp
  sim/test_constrained_implicit_euler.cpp
)
target_link_libraries(test_neural PRIVATE impulse_test_support impulse::neural impulse::io impulse::constrained
                      GTest::gtest_main impulse_hdf5)
target_compile_definitions(test_neural PRIVATE IMPULSE_ASSETS_DIR="${IMPULSE_ASSETS}")
gtest_discover_tests(test_neural DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# Its own binary: it replaces operator new to count allocations.
add_executable(test_network_kernels neural/test_network_kernels.cpp)
target_link_libraries(test_network_kernels PRIVATE impulse_test_support impulse::neural GTest::gtest_main)
gtest_discover_tests(test_network_kernels DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# The paper scenes' expected outcomes (tests/scenes/test_paper_scenes.cpp): a
# short version in CI, the full-length one behind `ctest -L paper`, and the
# full-length network outcomes with bf16 products behind `ctest -L bf16`
# (skipped on CPUs without AVX-512 BF16).
foreach(variant short full full_bf16)
  add_executable(test_paper_scenes_${variant} scenes/test_paper_scenes.cpp scenes/paper_scene_rollout.cpp)
  target_link_libraries(test_paper_scenes_${variant} PRIVATE impulse_test_support GTest::gtest_main)
  target_compile_definitions(test_paper_scenes_${variant} PRIVATE
                             IMPULSE_PAPER_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes/paper")
endforeach()
target_compile_definitions(test_paper_scenes_full PRIVATE IMPULSE_PAPER_FULL=1)
target_compile_definitions(test_paper_scenes_full_bf16 PRIVATE IMPULSE_PAPER_FULL=1 IMPULSE_PAPER_BF16=1)
gtest_discover_tests(test_paper_scenes_short DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit" TEST_PREFIX "short.")
gtest_discover_tests(test_paper_scenes_full DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "paper" TEST_PREFIX "full.")
gtest_discover_tests(test_paper_scenes_full_bf16 DISCOVERY_TIMEOUT 60 TEST_FILTER "-*_ie"
                     PROPERTIES LABELS "bf16" TEST_PREFIX "bf16.")

# The stability suite (tests/hard_cases/test_hard_cases.cpp, docs/robustness.md):
# a few steps of every case in CI, the scenes' full lengths behind
# `ctest -L hard_cases` (tools/hard-cases.sh also rewrites the table).
foreach(variant short full)
  add_executable(test_hard_cases_${variant} hard_cases/test_hard_cases.cpp)
  target_link_libraries(test_hard_cases_${variant} PRIVATE impulse_test_support GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(test_hard_cases_${variant} PRIVATE IMPULSE_BIN="$<TARGET_FILE:impulse-launcher>"
                             IMPULSE_HARD_CASES_DIR="${PROJECT_SOURCE_DIR}/tests/hard_cases")
  add_dependencies(test_hard_cases_${variant} impulse-launcher)
endforeach()
target_compile_definitions(test_hard_cases_full PRIVATE IMPULSE_HARD_CASES_FULL=1)
gtest_discover_tests(test_hard_cases_short DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit" TEST_PREFIX "short.")
gtest_discover_tests(test_hard_cases_full DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "hard_cases" TEST_PREFIX "full.")

# The installed program (`cmake --install`), run from another directory
# (tests/install/test_install.sh).
add_test(NAME install.InstalledImpulseRunsFromAnotherDirectory
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${CMAKE_BINARY_DIR} ${CMAKE_COMMAND})
set_tests_properties(install.InstalledImpulseRunsFromAnotherDirectory PROPERTIES LABELS "unit" TIMEOUT 300)

# The repository alone, copied where no shared/ is beside it, builds its
# benchmarks and runs one (tests/install/test_repository_copy.sh).
add_test(NAME install.RepositoryCopyBuildsAndRunsTheBenchmarks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_repository_copy.sh ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND})
set_tests_properties(install.RepositoryCopyBuildsAndRunsTheBenchmarks PROPERTIES LABELS "unit" TIMEOUT 900)

# The layout's dependency rule fires when broken (tests/cmake/test_link_rule.sh).
add_test(NAME build.LinkRuleFailsWhenAReaderLinksTheMesher
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake/test_link_rule.sh ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND})
set_tests_properties(build.LinkRuleFailsWhenAReaderLinksTheMesher PROPERTIES LABELS "unit" TIMEOUT 120)
