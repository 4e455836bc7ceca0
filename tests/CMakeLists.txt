find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 main compiled once and shared by every test executable.
add_library(rcac_test_main STATIC main.cpp)
target_link_libraries(rcac_test_main PUBLIC Catch2::Catch2 rcac::rcac)
# Eigen's run-time no-malloc switch is compiled in, and its assertions throw (eigen_assert.hpp).
target_compile_definitions(rcac_test_main PUBLIC EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(rcac_test_main PUBLIC -include ${CMAKE_CURRENT_SOURCE_DIR}/eigen_assert.hpp)

# The library's own tests: the core (updaters, regressors, deadzones, normalisations, protections,
# filters), the control layer (axis loop, augmentation, gate, cascade hold) and the closed loop
# through the vehicle layer. scripts/check.sh sanitize builds the target `library_tests` (one target,
# so that make builds its executables in parallel) and runs the CTest label `library`.
set(RCAC_LIBRARY_TESTS
    test_updater test_updater_behaviour test_updater_contract test_kernels test_robustness test_deadzone
    test_normalization test_protection test_regressor test_numeric test_signal_path
    test_mimo_updater test_axis_loop test_rcac_augmentation test_augmentation_protection
    test_faults test_closed_loop test_cascade_hold test_supervisor test_params_schema)
add_custom_target(library_tests)

# Every tests/test_*.cpp is its own executable; its TEST_CASEs become CTest tests.
file(GLOB RCAC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS RCAC_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rcac_test_main rcac_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(name IN_LIST RCAC_LIBRARY_TESTS)
    add_dependencies(library_tests ${name})
    catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 300 LABELS library)
  else()
    catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 300)
  endif()
endforeach()
foreach(name IN LISTS RCAC_LIBRARY_TESTS)
  if(NOT TARGET ${name})
    message(FATAL_ERROR "RCAC_LIBRARY_TESTS names ${name}, which is not a tests/test_*.cpp")
  endif()
endforeach()

# Extra test wiring (programs under test, install test) lives in tests/*.cmake.
file(GLOB RCAC_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS RCAC_TEST_CMAKE)
  include(${f})
endforeach()
