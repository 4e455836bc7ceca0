# A downstream project that uses rcac one of three ways (RCAC_CONSUME):
#   find_package     the installed package (CMAKE_PREFIX_PATH names its prefix)
#   add_subdirectory the source tree RCAC_SOURCE as a subproject
#   FetchContent     the same tree through FetchContent (SOURCE_DIR: no download)
# and builds one program per target, each linking that target alone: consumer_core (rcac::core),
# consumer_control, consumer_autopilot, consumer_sim, consumer_analysis and consumer_rcac. Each
# program checks which layers' headers its target makes visible (layers.hpp). The target
# leak_core (not built by default) must fail to compile: rcac::core and a control header.
# tests/install/run_install_test.cmake configures, builds and runs it once per way.
cmake_minimum_required(VERSION 3.16)
project(rcac_consumer LANGUAGES CXX)
set(RCAC_CONSUME find_package CACHE STRING "find_package, add_subdirectory or FetchContent")
set(RCAC_SOURCE "" CACHE PATH "rcac's source tree (add_subdirectory, FetchContent)")
set(RCAC_TARGETS core control autopilot sim analysis rcac)

if(RCAC_CONSUME STREQUAL "find_package")
  # Components are optional and load only what they need: the layers asked for and those below.
  find_package(rcac 0.1 REQUIRED COMPONENTS core)
  if(NOT TARGET rcac::core OR TARGET rcac::control OR TARGET rcac::rcac)
    message(FATAL_ERROR "find_package(rcac COMPONENTS core) must define rcac::core alone")
  endif()
  find_package(rcac 0.1 COMPONENTS autopilot)
  if(NOT TARGET rcac::control OR NOT TARGET rcac::autopilot OR TARGET rcac::sim)
    message(FATAL_ERROR "find_package(rcac COMPONENTS autopilot) must define core, control, autopilot")
  endif()
  find_package(rcac 0.1 QUIET COMPONENTS core no_such_layer)
  if(rcac_FOUND)
    message(FATAL_ERROR "find_package(rcac COMPONENTS no_such_layer) must fail")
  endif()
  find_package(rcac 0.1 REQUIRED)  # no components: everything
elseif(RCAC_CONSUME STREQUAL "add_subdirectory")
  add_subdirectory(${RCAC_SOURCE} rcac)
elseif(RCAC_CONSUME STREQUAL "FetchContent")
  include(FetchContent)
  FetchContent_Declare(rcac SOURCE_DIR ${RCAC_SOURCE})
  FetchContent_MakeAvailable(rcac)
else()
  message(FATAL_ERROR "RCAC_CONSUME: ${RCAC_CONSUME} (find_package, add_subdirectory, FetchContent)")
endif()

foreach(t IN LISTS RCAC_TARGETS)
  if(NOT TARGET rcac::${t})
    message(FATAL_ERROR "${RCAC_CONSUME}: no target rcac::${t}")
  endif()
  add_executable(consumer_${t} ${t}.cpp)
  target_link_libraries(consumer_${t} PRIVATE rcac::${t})
endforeach()
# analysis.cpp in full (rate_margin.hpp is by far the slowest header to compile) for the installed
# package only; the build-tree ways check its include roots (analysis.cpp).
if(NOT RCAC_CONSUME STREQUAL "find_package")
  target_compile_definitions(consumer_analysis PRIVATE RCAC_CONSUMER_LIGHT)
endif()
add_executable(leak_core EXCLUDE_FROM_ALL leak.cpp)
target_link_libraries(leak_core PRIVATE rcac::core)
