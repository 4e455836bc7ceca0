# tests/test_rcac_config.cpp checks the program's RCAC hyperparameter file (examples/quadcopter/
# rcac_config.cpp, in the quadcopter_experiment library defined after tests/; the name resolves at
# generate time) and reads documents with nlohmann/json, and the committed docs/tuning files.
if(TARGET test_rcac_config)
  if(RCAC_BUILD_EXAMPLES)
    find_package(nlohmann_json 3 REQUIRED)
    target_link_libraries(test_rcac_config PRIVATE quadcopter_experiment nlohmann_json::nlohmann_json)
    # docs/tuning/best.json and best.px4.params: the committed export, re-made and compared
    target_compile_definitions(test_rcac_config PRIVATE RCAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  else()
    message(FATAL_ERROR "test_rcac_config needs RCAC_BUILD_EXAMPLES=ON (the hyperparameter file)")
  endif()
endif()
