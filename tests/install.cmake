# Install test: install rcac into a scratch prefix, then configure, build and run a consumer that
# uses find_package(rcac) — the package config, version file and exported target must all work.
set(RCAC_INSTALL_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/install-test)
add_test(NAME install:consumer_builds_against_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DSCRATCH=${RCAC_INSTALL_SCRATCH}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
set_tests_properties(install:consumer_builds_against_installed_package PROPERTIES TIMEOUT 300)
