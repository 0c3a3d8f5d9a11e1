# One executable per topic; each test states its analytic expectation and tolerance.
function(crushbox_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE crushbox_core GTest::gtest_main ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
include(GoogleTest)
crushbox_test(test_smoke)
# Scenes, HDF5 output and the `crushbox scene` command (runs the built binary).
crushbox_test(test_scene crushbox_io)
target_compile_definitions(test_scene PRIVATE CRUSHBOX_EXE="$<TARGET_FILE:crushbox>"
  CRUSHBOX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_scene crushbox)
