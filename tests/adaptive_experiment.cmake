# tests/test_adaptive_experiment.cpp flies the experiment's runs: it links the program's own
# experiment library (examples/quadcopter/CMakeLists.txt, defined after tests/; the name resolves at
# generate time).
if(TARGET test_adaptive_experiment)
  if(RCAC_BUILD_EXAMPLES)
    target_link_libraries(test_adaptive_experiment PRIVATE quadcopter_experiment)
  else()
    message(FATAL_ERROR "test_adaptive_experiment needs RCAC_BUILD_EXAMPLES=ON (the experiment runner)")
  endif()
endif()
