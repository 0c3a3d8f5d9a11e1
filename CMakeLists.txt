cmake_minimum_required(VERSION 3.25)
project(crushbox VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# -O3 without -ffast-math: results must be reproducible bit for bit and IEEE-exact
# (fast-math would let the compiler reassociate sums differently per build).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
option(CRUSHBOX_NATIVE "Tune for the build machine (-march=native)" ON)
# -fno-math-errno/-fno-trapping-math change no value (IEEE results are the same); they let
# the pair loop use vector square roots and selects instead of branches.
# FMA contraction is disabled so that a value does not depend on how the compiler
# fused a multiply-add in one loop versus another (determinism across code paths).
add_compile_options(-Wall -Wextra -ffp-contract=off -fno-math-errno -fno-trapping-math)
if(CRUSHBOX_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json REQUIRED)

add_subdirectory(engine)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests/engine)
endif()
