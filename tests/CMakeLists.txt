find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 main compiled once and shared by every test executable.
add_library(rcac_test_main STATIC main.cpp)
target_link_libraries(rcac_test_main PUBLIC Catch2::Catch2 rcac::rcac)
# Eigen's run-time no-malloc switch is compiled in, and its assertions throw (eigen_assert.hpp).
target_compile_definitions(rcac_test_main PUBLIC EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(rcac_test_main PUBLIC -include ${CMAKE_CURRENT_SOURCE_DIR}/eigen_assert.hpp)

# Every tests/test_*.cpp is its own executable; its TEST_CASEs become CTest tests.
file(GLOB RCAC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS RCAC_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rcac_test_main rcac_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 300)
endforeach()

# Extra test wiring (programs under test, install test) lives in tests/*.cmake.
file(GLOB RCAC_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS RCAC_TEST_CMAKE)
  include(${f})
endforeach()
