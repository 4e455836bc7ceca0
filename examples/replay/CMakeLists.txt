find_package(CLI11 REQUIRED)
add_executable(rcac-replay replay.cpp replay_float.cpp replay_double.cpp mimo_float.cpp mimo_double.cpp
                           flown.cpp)
# flown.cpp (--rcac-config) reads the quadcopter program's hyperparameter file with the program's
# reader (examples/quadcopter, quadcopter_rcac_config) and runs the autopilot layer's rate
# augmentation, and --margin the analysis layer's rate-loop model; the rest of the tool uses the
# core only.
target_link_libraries(rcac-replay PRIVATE rcac::core rcac::analysis quadcopter_rcac_config CLI11::CLI11
                                          rcac_warnings)
install(TARGETS rcac-replay)
