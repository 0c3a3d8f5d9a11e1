# One executable per topic; each test states its analytic expectation and tolerance.
function(crushbox_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE crushbox_core GTest::gtest_main ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
include(GoogleTest)
crushbox_test(test_smoke)
