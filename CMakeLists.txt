cmake_minimum_required(VERSION 3.16)
project(rcac VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only retrospective cost adaptive control (RCAC) for flight stacks")

# The library alone needs Eigen only: a plain `cmake -S . -B build && cmake --install build`
# configures and installs the headers, the CMake package and rcac.pc. The tests (Catch2), the
# programs quadcopter, rcac-replay and siso (CLI11, nlohmann/json) and the host benchmarks (Google
# Benchmark) are off unless switched on; scripts/test.sh, scripts/run.sh and benchmarks/run_host.sh
# pass the switches they need. As a subproject (add_subdirectory/FetchContent) rcac adds neither
# targets nor flags either way.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(RCAC_TOP_LEVEL ON)
else()
  set(RCAC_TOP_LEVEL OFF)
endif()
option(RCAC_BUILD_TESTS "Build the rcac test suite (needs Catch2 2, CLI11, nlohmann_json)" OFF)
option(RCAC_BUILD_EXAMPLES "Build the programs quadcopter, rcac-replay, siso, mimo and install quadcopter and rcac-replay (needs CLI11, nlohmann_json)" OFF)
option(RCAC_BUILD_BENCHMARKS "Build the rcac host benchmarks (needs Google Benchmark)" OFF)
if(NOT RCAC_TOP_LEVEL)
  set(RCAC_BUILD_TESTS OFF)
  set(RCAC_BUILD_EXAMPLES OFF)
  set(RCAC_BUILD_BENCHMARKS OFF)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
include(GNUInstallDirs)

add_library(rcac INTERFACE)
add_library(rcac::rcac ALIAS rcac)
target_compile_features(rcac INTERFACE cxx_std_17)
target_link_libraries(rcac INTERFACE Eigen3::Eigen)
target_include_directories(rcac INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# Strict warnings for the project's own targets only (never propagated to consumers).
add_library(rcac_warnings INTERFACE)
target_compile_options(rcac_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion -Wold-style-cast
  -Wfloat-equal -Werror
  # clang's -Wdouble-promotion also flags double -> long double, which the tests' long-double
  # reference solutions do on purpose; float -> double stays an error under GCC.
  $<$<CXX_COMPILER_ID:Clang>:-Wno-double-promotion>)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND RCAC_TOP_LEVEL)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ---- install and package config ----
include(CMakePackageConfigHelpers)
install(TARGETS rcac EXPORT rcacTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT rcacTargets NAMESPACE rcac:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rcac)
configure_package_config_file(cmake/rcacConfig.cmake.in ${PROJECT_BINARY_DIR}/rcacConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rcac)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rcacConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/rcacConfig.cmake ${PROJECT_BINARY_DIR}/rcacConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rcac)
# pkg-config: `pkg-config --cflags rcac` gives rcac's and Eigen's include folders (eigen3.pc).
configure_file(cmake/rcac.pc.in ${PROJECT_BINARY_DIR}/rcac.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/rcac.pc DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)

if(RCAC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RCAC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(RCAC_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
