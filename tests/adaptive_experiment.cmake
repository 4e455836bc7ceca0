# tests/test_adaptive_experiment.cpp flies the experiment's runs (examples/quadcopter/experiment.cpp).
if(TARGET test_adaptive_experiment)
  find_package(Threads REQUIRED)
  target_sources(test_adaptive_experiment PRIVATE ${PROJECT_SOURCE_DIR}/examples/quadcopter/experiment.cpp)
  target_include_directories(test_adaptive_experiment PRIVATE ${PROJECT_SOURCE_DIR}/examples/quadcopter)
  target_link_libraries(test_adaptive_experiment PRIVATE Threads::Threads)
endif()
