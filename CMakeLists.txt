cmake_minimum_required(VERSION 3.16)
project(rcac VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only retrospective cost adaptive control (RCAC) for flight stacks")

# The library alone needs Eigen only: a plain `cmake -S . -B build && cmake --install build`
# configures and installs the headers, the CMake package and the pkg-config files. The tests (Catch2), the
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

# ---- the library: one INTERFACE target per layer, and the umbrella ----
# rcac::core (Eigen), rcac::control, rcac::autopilot, rcac::sim, rcac::analysis: each links the
# layer below it, so linking one brings in every lower layer. rcac::rcac links them all. Link the
# narrowest one a program needs; a flight computer needs at most rcac::autopilot (sim and analysis
# are host only). Each target's include root holds its own layer's headers only
# (cmake/rcac_layers.cmake), so a program that links rcac::core and includes <rcac/sim/sim.hpp>
# fails to compile, in the build tree (add_subdirectory, FetchContent) as against the installed
# package (each layer under include/rcac-<layer>/).
include(cmake/rcac_layers.cmake)
set(RCAC_LAYER_INCLUDE_ROOT ${PROJECT_BINARY_DIR}/rcac-include)
rcac_stage_layer_includes(${RCAC_LAYER_INCLUDE_ROOT} RCAC_LAYER_INCLUDES_STAGED)
if(NOT RCAC_LAYER_INCLUDES_STAGED)
  message(STATUS "rcac: no symbolic links here; in this build tree every layer sees all headers")
endif()
set(below "")
foreach(layer IN LISTS RCAC_LAYERS)
  add_library(rcac_${layer} INTERFACE)
  add_library(rcac::${layer} ALIAS rcac_${layer})
  set_target_properties(rcac_${layer} PROPERTIES EXPORT_NAME ${layer})
  if(RCAC_LAYER_INCLUDES_STAGED)
    set(build_root ${RCAC_LAYER_INCLUDE_ROOT}/${layer})
  else()
    set(build_root ${PROJECT_SOURCE_DIR}/include)
  endif()
  target_include_directories(rcac_${layer} INTERFACE
    $<BUILD_INTERFACE:${build_root}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rcac-${layer}>)
  if(below)
    target_link_libraries(rcac_${layer} INTERFACE rcac_${below})
  else()
    target_compile_features(rcac_${layer} INTERFACE cxx_std_17)
    target_link_libraries(rcac_${layer} INTERFACE Eigen3::Eigen)
  endif()
  set(below ${layer})
endforeach()
add_library(rcac INTERFACE)
add_library(rcac::rcac ALIAS rcac)
foreach(layer IN LISTS RCAC_LAYERS)
  target_link_libraries(rcac INTERFACE rcac_${layer})
endforeach()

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
# Headers: layer L under include/rcac-L/ (core: include/rcac-core/rcac/rcac.hpp and
# include/rcac-core/rcac/core/), the include root of the installed target rcac::L.
# CMake package: share/cmake/rcac/, one export file per layer and one for the umbrella; the package
# config (cmake/rcacConfig.cmake.in) loads the components asked for and the layers below them.
# pkg-config: share/pkgconfig/rcac-L.pc per layer (Requires: the layer below, core: eigen3) and
# rcac.pc (Requires: all of them).
include(CMakePackageConfigHelpers)
set(RCAC_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/rcac)
set(RCAC_LAYER_DESCRIPTION_core "RCAC updaters, regressors, deadzones, normalisations, protections, filters")
set(RCAC_LAYER_DESCRIPTION_control "per-axis loop block with RCAC augmentation, supervisor")
set(RCAC_LAYER_DESCRIPTION_autopilot "PX4-style cascade and adaptive autopilot (deployable, no heap)")
set(RCAC_LAYER_DESCRIPTION_sim "quadcopter simulator: plant, sensors, wind, faults, mission (host only)")
set(RCAC_LAYER_DESCRIPTION_analysis "linearised rate loop and its margins (allocates; host only)")
install(FILES include/rcac/rcac.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rcac-core/rcac)
set(below "")
foreach(layer IN LISTS RCAC_LAYERS)
  install(DIRECTORY include/rcac/${layer} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rcac-${layer}/rcac)
  install(TARGETS rcac_${layer} EXPORT rcac_${layer}_targets)
  install(EXPORT rcac_${layer}_targets NAMESPACE rcac:: DESTINATION ${RCAC_CMAKE_DIR}
          FILE rcac_${layer}_targets.cmake)
  set(RCAC_PC_NAME rcac-${layer})
  set(RCAC_PC_DESCRIPTION "rcac ${layer} layer: ${RCAC_LAYER_DESCRIPTION_${layer}}")
  if(below)
    set(RCAC_PC_REQUIRES "rcac-${below} = ${PROJECT_VERSION}")
  else()
    set(RCAC_PC_REQUIRES "eigen3 >= 3.4")
  endif()
  set(RCAC_PC_CFLAGS "-I\${includedir}/rcac-${layer}")
  configure_file(cmake/rcac.pc.in ${PROJECT_BINARY_DIR}/rcac-${layer}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/rcac-${layer}.pc DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)
  set(below ${layer})
endforeach()
install(TARGETS rcac EXPORT rcac_rcac_targets)
install(EXPORT rcac_rcac_targets NAMESPACE rcac:: DESTINATION ${RCAC_CMAKE_DIR}
        FILE rcac_rcac_targets.cmake)
set(RCAC_PC_NAME rcac)
set(RCAC_PC_DESCRIPTION "${PROJECT_DESCRIPTION}")
set(RCAC_PC_REQUIRES "")
foreach(layer IN LISTS RCAC_LAYERS)
  list(APPEND RCAC_PC_REQUIRES "rcac-${layer} = ${PROJECT_VERSION}")
endforeach()
string(REPLACE ";" ", " RCAC_PC_REQUIRES "${RCAC_PC_REQUIRES}")
set(RCAC_PC_CFLAGS "")
configure_file(cmake/rcac.pc.in ${PROJECT_BINARY_DIR}/rcac.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/rcac.pc DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)
configure_package_config_file(cmake/rcacConfig.cmake.in ${PROJECT_BINARY_DIR}/rcacConfig.cmake
  INSTALL_DESTINATION ${RCAC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rcacConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/rcacConfig.cmake ${PROJECT_BINARY_DIR}/rcacConfigVersion.cmake
  DESTINATION ${RCAC_CMAKE_DIR})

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
