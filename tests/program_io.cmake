# tests/test_program_io.cpp runs the three programs (quadcopter, rcac-replay, siso) on bad input
# and checks what they leave on disk; their paths are given at build time.
if(TARGET test_program_io)
  if(RCAC_BUILD_EXAMPLES)
    target_compile_definitions(test_program_io PRIVATE
      QUADCOPTER_PROGRAM="$<TARGET_FILE:quadcopter>" RCAC_REPLAY_PATH="$<TARGET_FILE:rcac-replay>"
      SISO_PROGRAM="$<TARGET_FILE:siso>")
    add_dependencies(test_program_io quadcopter rcac-replay siso)
    # kNumConfigs (experiment.hpp): how many runs an experiment flies per alpha and seed.
    target_include_directories(test_program_io PRIVATE ${PROJECT_SOURCE_DIR}/examples/quadcopter)
  endif()
endif()
