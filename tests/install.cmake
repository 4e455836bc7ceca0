# Install tests (tests/install/run_install_test.cmake): rcac installed from a plain configure has
# each layer in its own include root, export file and .pc file; a consumer with one program per
# target (rcac::core ... rcac::analysis, rcac::rcac) builds and runs through find_package (with
# components), add_subdirectory and FetchContent, and compiles with each .pc file's flags; no
# target shows a higher layer's headers. And a build with the programs installs them.
set(RCAC_INSTALL_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/install-test)
add_test(NAME install:consumer_builds_against_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DSCRATCH=${RCAC_INSTALL_SCRATCH}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
set_tests_properties(install:consumer_builds_against_installed_package PROPERTIES TIMEOUT 600)
if(RCAC_BUILD_EXAMPLES)
  # This build's own install (the programs are built before the tests run) into a scratch prefix:
  # bin/ holds quadcopter and rcac-replay, and the installed quadcopter runs.
  set(RCAC_TOOLS_PREFIX ${CMAKE_CURRENT_BINARY_DIR}/install-tools)
  add_test(NAME install:tools_are_installed
    COMMAND sh -c "rm -rf '${RCAC_TOOLS_PREFIX}' && '${CMAKE_COMMAND}' --install '${PROJECT_BINARY_DIR}' --prefix '${RCAC_TOOLS_PREFIX}' >/dev/null && test -x '${RCAC_TOOLS_PREFIX}/bin/rcac-replay' && '${RCAC_TOOLS_PREFIX}/bin/quadcopter' --duration 1 -q && test -f '${RCAC_TOOLS_PREFIX}/share/pkgconfig/rcac.pc'")
  set_tests_properties(install:tools_are_installed PROPERTIES TIMEOUT 120)
endif()
