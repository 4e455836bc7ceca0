# Install and consumer test (tests/install.cmake). Configures rcac as a user would, with no
# switches (the library alone: Eigen only, no tests/examples/benchmarks), installs it into a
# scratch prefix and checks the layout: each layer's headers under include/rcac-<layer>/, one CMake
# export file and one .pc per layer. Then the consumer project (tests/install/consumer) is
# configured, built and run three ways, find_package (installed package; its components),
# add_subdirectory and FetchContent (this source tree), each with one program per target; and the
# same programs are compiled with the flags of each installed .pc file (pkg-config). Every program
# checks that its target shows its own and lower layers' headers and no higher one; a program
# built against rcac::core that includes a control header must fail to compile, every way.
# Programs are built without optimisation: the test checks usage requirements, not code. It takes
# about 40 s on two otherwise idle cores.
file(REMOVE_RECURSE ${SCRATCH})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()
# A command that must fail because the compiler does not find rcac/control/control.hpp (GCC: "No
# such file", clang: "file not found"); any other failure, or success, fails the test.
function(run_must_not_find_control)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "built, but rcac::core must not see control headers: ${ARGN}")
  endif()
  if(NOT "${out}${err}" MATCHES "rcac/control/control\\.hpp[^\n]*(No such file|not found)")
    message(FATAL_ERROR "failed, but not for the missing control header: ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
set(targets core control autopilot sim analysis rcac)
set(layers core control autopilot sim analysis)
string(TIMESTAMP t0 "%s")

run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${SCRATCH}/build -DCMAKE_INSTALL_PREFIX=${SCRATCH}/prefix)
# A plain configure must not have looked for Catch2, CLI11, nlohmann_json or Google Benchmark.
foreach(dir tests examples benchmarks)
  if(EXISTS ${SCRATCH}/build/${dir})
    message(FATAL_ERROR "a plain configure configured ${dir}/ (it must need Eigen only)")
  endif()
endforeach()
run(${CMAKE_COMMAND} --build ${SCRATCH}/build)
run(${CMAKE_COMMAND} --install ${SCRATCH}/build)
set(prefix ${SCRATCH}/prefix)
foreach(f include/rcac-core/rcac/rcac.hpp include/rcac-core/rcac/core/updater.hpp
          include/rcac-control/rcac/control/control.hpp
          include/rcac-autopilot/rcac/autopilot/adaptive_autopilot.hpp
          include/rcac-sim/rcac/sim/sim.hpp include/rcac-analysis/rcac/analysis/rate_margin.hpp
          share/cmake/rcac/rcacConfig.cmake share/cmake/rcac/rcacConfigVersion.cmake
          share/pkgconfig/rcac.pc)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
foreach(layer IN LISTS layers)
  foreach(f share/cmake/rcac/rcac_${layer}_targets.cmake share/pkgconfig/rcac-${layer}.pc)
    if(NOT EXISTS ${prefix}/${f})
      message(FATAL_ERROR "not installed: ${f}")
    endif()
  endforeach()
endforeach()
# No shared include root: a -I<prefix>/include would see nothing of rcac.
if(EXISTS ${prefix}/include/rcac)
  message(FATAL_ERROR "headers installed under include/rcac/ (each layer belongs in include/rcac-<layer>/)")
endif()
string(TIMESTAMP t1 "%s")
math(EXPR dt "${t1} - ${t0}")
message(STATUS "install: ${dt} s")

# 1.-3. The consumer project, three ways.
foreach(way find_package add_subdirectory FetchContent)
  string(TIMESTAMP t0 "%s")
  set(bin ${SCRATCH}/consumer-${way})
  run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${bin} -DRCAC_CONSUME=${way} -DRCAC_SOURCE=${SOURCE_DIR}
      -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE= -DCMAKE_CXX_COMPILER=${CXX})
  # As a subproject rcac adds no tests, programs or benchmarks.
  foreach(dir rcac/tests rcac/examples _deps/rcac-build/tests _deps/rcac-build/examples)
    if(EXISTS ${bin}/${dir})
      message(FATAL_ERROR "${way}: rcac as a subproject configured ${dir}")
    endif()
  endforeach()
  run(${CMAKE_COMMAND} --build ${bin} --parallel 2)
  foreach(t IN LISTS targets)
    run(${bin}/consumer_${t})
  endforeach()
  run_must_not_find_control(${CMAKE_COMMAND} --build ${bin} --target leak_core)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  message(STATUS "${way}: ${dt} s")
endforeach()

# 4. pkg-config, from the installed .pc files only (PKG_CONFIG_PATH names the scratch prefix).
string(TIMESTAMP t0 "%s")
find_program(PKG_CONFIG pkg-config REQUIRED)
foreach(t IN LISTS targets)
  if(t STREQUAL "rcac")
    set(pc rcac)
  else()
    set(pc rcac-${t})
  endif()
  run(${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${prefix}/share/pkgconfig ${PKG_CONFIG} --cflags ${pc})
  string(STRIP "${run_out}" cflags)
  separate_arguments(cflags UNIX_COMMAND "${cflags}")
  # The -I of the layer itself names the installed tree (the umbrella only chains the others').
  if(NOT t STREQUAL "rcac")
    set(found OFF)
    foreach(flag IN LISTS cflags)
      if(flag MATCHES "^-I(.*)")
        set(dir "${CMAKE_MATCH_1}")  # expanded only after the match, hence two steps
        if(EXISTS "${dir}/rcac/${t}")
          file(REAL_PATH "${dir}" dir)
          file(REAL_PATH "${prefix}/include/rcac-${t}" want)
          if(dir STREQUAL want)
            set(found ON)
          endif()
        endif()
      endif()
    endforeach()
    if(NOT found)
      message(FATAL_ERROR "pkg-config --cflags ${pc} does not name ${prefix}/include/rcac-${t}: ${cflags}")
    endif()
  endif()
  if(t STREQUAL "core")
    # The smallest program is built and run; the others only compiled (-fsyntax-only): the flags
    # are what is tested, and the CMake ways above already ran the same code.
    run(${CXX} -std=c++17 ${cflags} ${CONSUMER_DIR}/core.cpp -o ${SCRATCH}/consumer_pc_core)
    run(${SCRATCH}/consumer_pc_core)
    run_must_not_find_control(${CXX} -std=c++17 -fsyntax-only ${cflags} ${CONSUMER_DIR}/leak.cpp)
  else()
    run(${CXX} -std=c++17 -fsyntax-only -DRCAC_CONSUMER_LIGHT ${cflags} ${CONSUMER_DIR}/${t}.cpp)
  endif()
endforeach()
string(TIMESTAMP t1 "%s")
math(EXPR dt "${t1} - ${t0}")
message(STATUS "pkg-config: ${dt} s")
message(STATUS "rcac installed into ${prefix}; consumer of every target built and run through "
               "find_package, add_subdirectory, FetchContent, compiled with pkg-config's flags")
