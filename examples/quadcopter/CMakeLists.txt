# quadcopter: the closed-loop program (examples/quadcopter/README.md).
# Three translation units so that the heavy parts build in parallel and are not rebuilt together:
# flight.cpp (the autopilot templates), main.cpp (CLI11), summary.cpp (nlohmann/json).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# experiment.cpp: the `experiment` subcommand (its own flight runner over the adaptive autopilot),
# a library of its own so that the test suite links the same object instead of compiling it again.
# rcac_config.cpp: the RCAC hyperparameter file (JSON) and its PX4 parameter export, used by both
# subcommands.
add_library(quadcopter_experiment STATIC experiment.cpp experiment_shard.cpp rcac_config.cpp)
target_include_directories(quadcopter_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadcopter_experiment PUBLIC rcac::rcac Threads::Threads
                      PRIVATE rcac_warnings nlohmann_json::nlohmann_json)
add_executable(quadcopter main.cpp flight.cpp summary.cpp margin.cpp)
target_link_libraries(quadcopter PRIVATE quadcopter_experiment rcac::rcac CLI11::CLI11
                                         nlohmann_json::nlohmann_json rcac_warnings Threads::Threads)
install(TARGETS quadcopter)
