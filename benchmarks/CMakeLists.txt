# Host benchmarks: Google Benchmark timings and callgrind instruction counts of the per-step
# kernels. The Cortex-M builds are a separate CMake project under embedded/ (cross toolchain files).
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "rcac: Google Benchmark not found (scripts/deps.sh bench); host benchmarks skipped")
  return()
endif()

# The kernels are compiled once, with the project's flags (no -march=native: valgrind must run them).
add_library(rcac_bench_kernels STATIC kernels.cpp kernels_double.cpp kernels_components.cpp baseline_kernels.cpp
  kernels_autopilot.cpp kernels_plant.cpp)
# rcac::sim: the plant-step kernel and the autopilot case's set-up (the x500 geometry).
target_link_libraries(rcac_bench_kernels PUBLIC rcac::sim PRIVATE rcac_warnings)
target_include_directories(rcac_bench_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(rcac_bench bench_host.cpp)
target_link_libraries(rcac_bench PRIVATE rcac_bench_kernels benchmark::benchmark rcac_warnings)

add_executable(rcac_icount icount_host.cpp)
target_link_libraries(rcac_icount PRIVATE rcac_bench_kernels rcac_warnings)

# The closed-loop real-time factor of a 60 s mission (one thread, wall clock).
add_executable(rcac_rtf rtf_host.cpp)
target_link_libraries(rcac_rtf PRIVATE rcac::sim rcac_warnings)
