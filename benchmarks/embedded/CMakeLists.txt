# Bare-metal Cortex-M images of the benchmark kernels (issue 5). Configure with a toolchain file:
#   cmake -S benchmarks/embedded -B build-m7 -DCMAKE_TOOLCHAIN_FILE=benchmarks/embedded/cortex-m7.cmake
#   cmake --build build-m7 -j2
# run_embedded.sh does this for both cores and runs the images under qemu-system-arm.
cmake_minimum_required(VERSION 3.16)
project(rcac_embedded_bench LANGUAGES C CXX ASM)

if(NOT DEFINED RCAC_TARGET_NAME)
  message(FATAL_ERROR "configure with -DCMAKE_TOOLCHAIN_FILE=benchmarks/embedded/cortex-m4.cmake or cortex-m7.cmake")
endif()
# Only the toolchain file's flags (-O2 … -DNDEBUG): no build-type flags on top.
set(CMAKE_BUILD_TYPE "" CACHE STRING "" FORCE)

set(RCAC_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(EIGEN3_INCLUDE_DIR /usr/include/eigen3 CACHE PATH "Eigen 3.4 headers (Debian libeigen3-dev)")

add_executable(rcac_bench_${RCAC_TARGET_NAME}.elf
  ${CMAKE_CURRENT_SOURCE_DIR}/startup.S
  ${CMAKE_CURRENT_SOURCE_DIR}/harness.cpp
  ${RCAC_ROOT}/benchmarks/kernels.cpp
  ${RCAC_ROOT}/benchmarks/kernels_components.cpp
  ${RCAC_ROOT}/benchmarks/kernels_autopilot.cpp
  $<$<BOOL:${RCAC_BENCH_DOUBLE}>:${RCAC_ROOT}/benchmarks/kernels_double.cpp>)
# The harness only sets up and times; its code is outside every measured window except timed_call(),
# which is the same for all kernels and calibrated away. -O1 halves the build time.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/harness.cpp PROPERTIES COMPILE_OPTIONS -O1)
set_target_properties(rcac_bench_${RCAC_TARGET_NAME}.elf PROPERTIES CXX_STANDARD 17 CXX_EXTENSIONS ON)
target_include_directories(rcac_bench_${RCAC_TARGET_NAME}.elf PRIVATE ${RCAC_ROOT}/include ${RCAC_ROOT}/benchmarks)
target_include_directories(rcac_bench_${RCAC_TARGET_NAME}.elf SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIR})
if(RCAC_BENCH_DOUBLE)
  set(dbl 1)
else()
  set(dbl 0)
endif()
target_compile_definitions(rcac_bench_${RCAC_TARGET_NAME}.elf PRIVATE
  RCAC_TARGET_NAME="${RCAC_TARGET_NAME}" RCAC_BENCH_DOUBLE_ON_TARGET=${dbl} RCAC_BENCH_TABLE=64 RCAC_BENCH_NO_PLANT)
if(NOT RCAC_BENCH_DOUBLE)
  # No double RCAC kernels on the M4F (software floating point); the scalar maps keep theirs.
  target_compile_definitions(rcac_bench_${RCAC_TARGET_NAME}.elf PRIVATE RCAC_BENCH_NO_DOUBLE)
endif()
target_compile_options(rcac_bench_${RCAC_TARGET_NAME}.elf PRIVATE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion
  -Wold-style-cast -Wfloat-equal -Werror -ffunction-sections -fdata-sections -fstack-usage
  -fcallgraph-info=su>)
target_link_options(rcac_bench_${RCAC_TARGET_NAME}.elf PRIVATE
  -nostartfiles -T ${CMAKE_CURRENT_SOURCE_DIR}/linker.ld --specs=nano.specs -Wl,--gc-sections
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/rcac_bench_${RCAC_TARGET_NAME}.map)
set_target_properties(rcac_bench_${RCAC_TARGET_NAME}.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/linker.ld)
