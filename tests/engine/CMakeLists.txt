# One executable per topic; each test states its analytic expectation and tolerance.
function(crushbox_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE crushbox_core GTest::gtest_main ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
include(GoogleTest)
crushbox_test(test_normal_impact)
crushbox_test(test_oblique_impact)
crushbox_test(test_rolling)
crushbox_test(test_neighbour_list)
# Scenes, HDF5 output, the scene run and the `crushbox scene` command (runs the built binary).
crushbox_test(test_scene crushbox_run)
target_compile_definitions(test_scene PRIVATE CRUSHBOX_EXE="$<TARGET_FILE:crushbox>"
  CRUSHBOX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_scene crushbox)
crushbox_test(test_determinism)
crushbox_test(test_particle_stress)
crushbox_test(test_time_step)
crushbox_test(test_crush_criterion)
crushbox_test(test_fragment_geometry)
crushbox_test(test_fragment_replacement)
crushbox_test(test_damping)
# The direct shear apparatus (docs/shear.md): configs, and end-to-end runs of the built
# binary on a small specimen. The consolidated state is prepared once (a ctest fixture)
# and shared by the shear tests.
crushbox_test(test_shear_config crushbox_io)
crushbox_test(test_shear_schedule crushbox_io)
crushbox_test(test_shear_balances crushbox_io)
target_compile_definitions(test_shear_config PRIVATE CRUSHBOX_EXE="$<TARGET_FILE:crushbox>"
  CRUSHBOX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_shear_config crushbox)
set(CRUSHBOX_SHEAR_FIXTURE_DIR "${CMAKE_CURRENT_BINARY_DIR}/shear_fixture")
foreach(t test_shear_prepare test_shear_run test_robustness)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE crushbox_io GTest::gtest_main)
  target_compile_definitions(${t} PRIVATE CRUSHBOX_EXE="$<TARGET_FILE:crushbox>"
    CRUSHBOX_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SHEAR_FIXTURE_DIR="${CRUSHBOX_SHEAR_FIXTURE_DIR}")
  add_dependencies(${t} crushbox)
endforeach()
gtest_discover_tests(test_shear_prepare DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_SETUP shear_state TIMEOUT 600)
gtest_discover_tests(test_shear_run DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED shear_state TIMEOUT 600)
# Full disks (a tiny tmpfs, skipped without root), corrupt states, odd resumes.
gtest_discover_tests(test_robustness DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED shear_state TIMEOUT 300)
