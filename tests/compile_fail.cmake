# Compile-fail tests of the augmentation capabilities (control/axis_loop.hpp, supervisor.hpp): each
# tests/compile_fail/*.cpp is only parsed and instantiated (-fsyntax-only, about a second) and must
# fail with the message of its `// expect:` line, or, without one, compile.
get_target_property(rcac_cf_eigen Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
string(REPLACE ";" "|" rcac_cf_eigen "${rcac_cf_eigen}")
file(GLOB RCAC_COMPILE_FAIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/*.cpp)
foreach(src IN LISTS RCAC_COMPILE_FAIL_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME compile_fail:${name}
           COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSRC=${src}
                   -DINCLUDES=${PROJECT_SOURCE_DIR}/include
                   "-DSYSTEM_INCLUDES=${rcac_cf_eigen}" -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/run.cmake)
  set_tests_properties(compile_fail:${name} PROPERTIES TIMEOUT 120 LABELS library)
endforeach()
