# tests/test_oscillation_measure.cpp tests the quadcopter program's oscillation measure, a header
# of the program (examples/quadcopter/oscillation.hpp, no rcac dependency).
if(TARGET test_oscillation_measure)
  target_include_directories(test_oscillation_measure PRIVATE ${PROJECT_SOURCE_DIR}/examples/quadcopter)
endif()
