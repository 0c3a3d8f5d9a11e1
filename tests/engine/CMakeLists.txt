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
# Scenes, HDF5 output and the `crushbox scene` command (runs the built binary).
crushbox_test(test_scene crushbox_io)
target_compile_definitions(test_scene PRIVATE CRUSHBOX_EXE="$<TARGET_FILE:crushbox>"
  CRUSHBOX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_scene crushbox)
crushbox_test(test_determinism)
crushbox_test(test_particle_stress)
crushbox_test(test_time_step)
