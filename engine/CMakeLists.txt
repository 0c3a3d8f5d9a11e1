# crushbox_physics + core: no I/O, testable alone.
# The shear apparatus (shear/) is protocol only, no file I/O either.
file(GLOB CRUSHBOX_SHEAR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/crushbox/shear/*.cpp)
add_library(crushbox_core
  src/crushbox/core/particles.cpp
  src/crushbox/core/wall.cpp
  src/crushbox/core/simulation.cpp
  src/crushbox/core/fragmentation.cpp
  ${CRUSHBOX_SHEAR_SOURCES})
target_include_directories(crushbox_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(crushbox_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)

# I/O: HDF5 (C API behind RAII), YAML scenes, LAMMPS data files.
file(GLOB CRUSHBOX_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/crushbox/io/*.cpp)
add_library(crushbox_io ${CRUSHBOX_IO_SOURCES})
target_link_libraries(crushbox_io PUBLIC crushbox_core HDF5::HDF5 yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(crushbox_io PUBLIC
  CRUSHBOX_VERSION="${PROJECT_VERSION}" CRUSHBOX_GIT_COMMIT="${CRUSHBOX_GIT_COMMIT}")

# The command-line tool: one file per subcommand.
file(GLOB CRUSHBOX_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(crushbox ${CRUSHBOX_APP_SOURCES})
target_link_libraries(crushbox PRIVATE crushbox_io CLI11::CLI11)
