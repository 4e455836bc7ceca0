# rcac-replay is tested as a program: it must reproduce the batch minimiser on a log it has not seen.
if(RCAC_BUILD_EXAMPLES)
  foreach(name IN ITEMS test_replay_tool test_replay_mimo)
    add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/replay/${name}.cpp)
    target_link_libraries(${name} PRIVATE rcac_test_main rcac_warnings)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE RCAC_REPLAY_PATH="$<TARGET_FILE:rcac-replay>")
    add_dependencies(${name} rcac-replay)
    catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 120)
  endforeach()
  # The flight-log replay (--rcac-config) against the quadcopter program's own flight.
  add_executable(test_replay_flight ${CMAKE_CURRENT_SOURCE_DIR}/replay/test_replay_flight.cpp)
  target_link_libraries(test_replay_flight PRIVATE rcac_test_main rcac_warnings)
  target_include_directories(test_replay_flight PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_replay_flight PRIVATE RCAC_REPLAY_PATH="$<TARGET_FILE:rcac-replay>"
                             QUADCOPTER_PROGRAM="$<TARGET_FILE:quadcopter>")
  add_dependencies(test_replay_flight rcac-replay quadcopter)
  catch_discover_tests(test_replay_flight TEST_PREFIX "test_replay_flight:" PROPERTIES TIMEOUT 300)
endif()
