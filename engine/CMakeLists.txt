# crushbox_physics + core: no I/O, testable alone.
# The shear apparatus (shear/) is protocol only, no file I/O either.
file(GLOB CRUSHBOX_SHEAR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/crushbox/shear/*.cpp)
add_library(crushbox_core
  src/crushbox/core/particles.cpp
  src/crushbox/core/wall.cpp
  src/crushbox/core/contact_archive.cpp
  src/crushbox/core/neighbour_list.cpp
  src/crushbox/core/pair_forces.cpp
  src/crushbox/core/wall_contacts.cpp
  src/crushbox/core/integrator.cpp
  src/crushbox/core/simulation.cpp
  src/crushbox/core/fragment_replacement.cpp
  ${CRUSHBOX_SHEAR_SOURCES})
target_include_directories(crushbox_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(crushbox_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)

# I/O: file formats only: HDF5 (C API behind RAII), YAML scenes and run configs, LAMMPS
# data files, shear state and result files.
file(GLOB CRUSHBOX_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/crushbox/io/*.cpp)
# The git commit in every output file is stamped at build time (cmake/commit_stamp.cmake):
# a configure-time value went stale when commits were built without reconfiguring.
set(CRUSHBOX_COMMIT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/crushbox_commit.h)
add_custom_target(crushbox_commit_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${CRUSHBOX_COMMIT_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/commit_stamp.cmake
  BYPRODUCTS ${CRUSHBOX_COMMIT_HEADER}
  COMMENT "Stamping the git commit for provenance")
add_library(crushbox_io ${CRUSHBOX_IO_SOURCES})
add_dependencies(crushbox_io crushbox_commit_stamp)
target_include_directories(crushbox_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(crushbox_io PUBLIC crushbox_core HDF5::HDF5 yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(crushbox_io PUBLIC CRUSHBOX_VERSION="${PROJECT_VERSION}")

# The run drivers (run/): the shear stages' loop with checkpoints, progress and instability
# stop, and the scene run; they step the simulation and hand its state to io/ to store.
file(GLOB CRUSHBOX_RUN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/crushbox/run/*.cpp)
add_library(crushbox_run ${CRUSHBOX_RUN_SOURCES})
target_link_libraries(crushbox_run PUBLIC crushbox_io)

# The command-line tool: one file per subcommand.
file(GLOB CRUSHBOX_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(crushbox ${CRUSHBOX_APP_SOURCES})
target_link_libraries(crushbox PRIVATE crushbox_run CLI11::CLI11)
