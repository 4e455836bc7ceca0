# The quadcopter program under test (tests/test_quadcopter_program.cpp): its path, its build
# before the test, and nlohmann/json to read its summary. The program is defined later (examples/
# is added after tests/); the generator expression and add_dependencies resolve at generate time.
if(RCAC_BUILD_EXAMPLES AND TARGET test_quadcopter_program)
  find_package(nlohmann_json 3 REQUIRED)
  target_compile_definitions(test_quadcopter_program PRIVATE
    QUADCOPTER_PROGRAM="$<TARGET_FILE:quadcopter>")
  target_link_libraries(test_quadcopter_program PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(test_quadcopter_program quadcopter)
  # The program's oscillation measure (a header without rcac dependencies), to recompute it.
  target_include_directories(test_quadcopter_program PRIVATE ${PROJECT_SOURCE_DIR}/examples/quadcopter)
endif()
