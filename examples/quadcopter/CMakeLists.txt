# quadcopter: the closed-loop program (examples/quadcopter/README.md).
# Translation units that build in parallel and are not rebuilt together: flight.cpp (the one
# flight runner's instantiations: the autopilot templates), main.cpp (the subcommands),
# flight_options.cpp (the flags of a flight, CLI11), experiment_cli.cpp (the experiment's flags),
# summary.cpp (nlohmann/json), margin.cpp.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# The RCAC hyperparameter file (rcac_config.cpp): a library of its own, which rcac-replay
# (--rcac-config) links too, so that the replay reads the file with the code the flight reads it
# with. The flight runner (flight.cpp, px4_log.cpp) and the experiment's run table (experiment.cpp,
# experiment_shard.cpp): another, so that the test suite links the same objects instead of
# compiling them again.
add_library(quadcopter_rcac_config STATIC rcac_config.cpp)
target_include_directories(quadcopter_rcac_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadcopter_rcac_config PUBLIC rcac::autopilot
                      PRIVATE rcac_warnings nlohmann_json::nlohmann_json)
add_library(quadcopter_experiment STATIC flight.cpp experiment.cpp experiment_shard.cpp px4_log.cpp
            pil_link.cpp)
# benchmarks/embedded: pil/pil_protocol.hpp, the processor-in-the-loop wire format the image shares.
target_include_directories(quadcopter_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/benchmarks/embedded)
target_link_libraries(quadcopter_experiment PUBLIC rcac::sim quadcopter_rcac_config Threads::Threads
                      PRIVATE rcac_warnings nlohmann_json::nlohmann_json)
add_executable(quadcopter main.cpp flight_options.cpp experiment_cli.cpp summary.cpp margin.cpp)
# rcac::analysis for margin.cpp (the rate loop's margins); the rest is rcac::sim.
target_link_libraries(quadcopter PRIVATE quadcopter_experiment rcac::sim rcac::analysis CLI11::CLI11
                                         nlohmann_json::nlohmann_json rcac_warnings Threads::Threads)
install(TARGETS quadcopter)
