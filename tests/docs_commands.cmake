# tests/test_docs_commands.cpp runs quadcopter and rcac-replay (their --help, a default flight, a
# short experiment) and reads the Markdown files of the source tree.
if(TARGET test_docs_commands)
  if(RCAC_BUILD_EXAMPLES)
    target_compile_definitions(test_docs_commands PRIVATE
      QUADCOPTER_PROGRAM="$<TARGET_FILE:quadcopter>" RCAC_REPLAY_PATH="$<TARGET_FILE:rcac-replay>"
      RCAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(test_docs_commands quadcopter rcac-replay)
  endif()
endif()
