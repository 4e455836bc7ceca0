find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 main compiled once and shared by every test executable. It links rcac::core only (Eigen
# and the no-malloc switch below); each test adds the layer it tests (RCAC_TESTS_<layer>).
add_library(rcac_test_main STATIC main.cpp)
target_link_libraries(rcac_test_main PUBLIC Catch2::Catch2 rcac::core)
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
    test_faults test_closed_loop test_cascade_hold test_supervisor test_px4_rate_control
    test_params_schema)
add_custom_target(library_tests)

# The narrowest library target each test links (rcac::<layer>): the highest layer whose headers it
# (or a test or example header it includes) uses. A layer's target sees no header above it, so a
# test listed too low fails to compile. Every tests/test_*.cpp is in exactly one list; core also
# holds the tests that use no rcac header at all (the programs' tests).
set(RCAC_TESTS_core
    test_baseline_equivalence test_deadzone test_erf test_kernels test_mimo_example
    test_mimo_regressor test_mimo_updater test_normalization test_numeric test_protection
    test_regressor test_robustness test_siso_example test_updater test_updater_behaviour
    test_updater_contract test_docs_commands test_oscillation_measure test_quadcopter_program)
set(RCAC_TESTS_control test_augmentation_protection test_axis_loop)
set(RCAC_TESTS_autopilot test_attitude test_position_control test_px4_rate_control test_rcac_config
    test_signal_path)
set(RCAC_TESTS_sim
    test_adaptive_experiment test_cascade_hold test_closed_loop test_faults test_mission test_mixer
    test_params_schema test_plant test_plant_presets test_program_io test_rcac_augmentation test_sensors
    test_supervisor)
set(RCAC_TESTS_analysis test_rate_margin)

# Every tests/test_*.cpp is its own executable; its TEST_CASEs become CTest tests.
file(GLOB RCAC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS RCAC_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  set(layer "")
  foreach(l IN LISTS RCAC_LAYERS)
    if(name IN_LIST RCAC_TESTS_${l})
      if(layer)
        message(FATAL_ERROR "${name} is in RCAC_TESTS_${layer} and RCAC_TESTS_${l}")
      endif()
      set(layer ${l})
    endif()
  endforeach()
  if(NOT layer)
    message(FATAL_ERROR "${name}: add it to the RCAC_TESTS_<layer> list of the layer it tests")
  endif()
  target_link_libraries(${name} PRIVATE rcac_test_main rcac::${layer} rcac_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(name IN_LIST RCAC_LIBRARY_TESTS)
    add_dependencies(library_tests ${name})
    catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 300 LABELS library)
  else()
    catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 300)
  endif()
endforeach()
foreach(name IN LISTS RCAC_TESTS_core RCAC_TESTS_control RCAC_TESTS_autopilot RCAC_TESTS_sim
                     RCAC_TESTS_analysis)
  if(NOT TARGET ${name})
    message(FATAL_ERROR "an RCAC_TESTS_<layer> list names ${name}, which is not a tests/test_*.cpp")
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
