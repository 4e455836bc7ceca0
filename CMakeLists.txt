cmake_minimum_required(VERSION 3.16)
project(rcac VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only retrospective cost adaptive control (RCAC) for flight stacks")

# Tests, examples and benchmarks are built only when rcac is the top-level project, so that
# add_subdirectory()/FetchContent users inherit neither targets nor flags.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(RCAC_TOP_LEVEL ON)
else()
  set(RCAC_TOP_LEVEL OFF)
endif()
option(RCAC_BUILD_TESTS "Build the rcac test suite" ${RCAC_TOP_LEVEL})
option(RCAC_BUILD_EXAMPLES "Build the rcac examples and tools" ${RCAC_TOP_LEVEL})
option(RCAC_BUILD_BENCHMARKS "Build the rcac host benchmarks" ${RCAC_TOP_LEVEL})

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
  -Wfloat-equal -Werror)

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
