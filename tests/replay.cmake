# rcac-replay is tested as a program: it must reproduce the batch minimiser on a log it has not seen.
if(RCAC_BUILD_EXAMPLES)
  add_executable(test_replay_tool ${CMAKE_CURRENT_SOURCE_DIR}/replay/test_replay_tool.cpp)
  target_link_libraries(test_replay_tool PRIVATE rcac_test_main rcac_warnings)
  target_include_directories(test_replay_tool PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_replay_tool PRIVATE RCAC_REPLAY_PATH="$<TARGET_FILE:rcac-replay>")
  add_dependencies(test_replay_tool rcac-replay)
  catch_discover_tests(test_replay_tool TEST_PREFIX "test_replay_tool:" PROPERTIES TIMEOUT 120)
endif()
