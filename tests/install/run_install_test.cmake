# Install test (tests/install.cmake): configure rcac as a user would, with no switches (the
# library alone: Eigen only, no tests/examples/benchmarks), install it into a scratch prefix, then
# build and run the consumer twice: through find_package(rcac) (package config, version file,
# exported target) and through pkg-config (rcac.pc, which requires eigen3.pc).
file(REMOVE_RECURSE ${SCRATCH})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${SCRATCH}/build -DCMAKE_INSTALL_PREFIX=${SCRATCH}/prefix)
# A plain configure must not have looked for Catch2, CLI11, nlohmann_json or Google Benchmark.
foreach(dir tests examples benchmarks)
  if(EXISTS ${SCRATCH}/build/${dir})
    message(FATAL_ERROR "a plain configure configured ${dir}/ (it must need Eigen only)")
  endif()
endforeach()
run(${CMAKE_COMMAND} --build ${SCRATCH}/build)
run(${CMAKE_COMMAND} --install ${SCRATCH}/build)
# 1. CMake package.
run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${SCRATCH}/consumer -DCMAKE_PREFIX_PATH=${SCRATCH}/prefix
    -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${SCRATCH}/consumer)
run(${SCRATCH}/consumer/consumer)
# 2. pkg-config, from the installed rcac.pc only (PKG_CONFIG_PATH names the scratch prefix).
find_program(PKG_CONFIG pkg-config REQUIRED)
run(${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${SCRATCH}/prefix/share/pkgconfig
    ${PKG_CONFIG} --cflags rcac)
string(STRIP "${run_out}" cflags)
separate_arguments(cflags UNIX_COMMAND "${cflags}")
set(found_headers OFF)
foreach(flag IN LISTS cflags)
  if(flag MATCHES "^-I(.*)")
    set(dir "${CMAKE_MATCH_1}")  # expanded only after the match, hence two steps
    if(EXISTS "${dir}/rcac/rcac.hpp")
      file(REAL_PATH "${dir}" dir)
      file(REAL_PATH "${SCRATCH}/prefix/include" want)
      if(dir STREQUAL want)
        set(found_headers ON)
      endif()
    endif()
  endif()
endforeach()
if(NOT found_headers)
  message(FATAL_ERROR "pkg-config --cflags rcac does not name the installed headers: ${cflags}")
endif()
run(${CXX} -std=c++17 -O2 ${cflags} ${CONSUMER_DIR}/main.cpp -o ${SCRATCH}/consumer_pc)
run(${SCRATCH}/consumer_pc)
message(STATUS "consumer built against ${SCRATCH}/prefix (CMake package and pkg-config) and ran")
