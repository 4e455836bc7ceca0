find_package(CLI11 REQUIRED)
add_executable(rcac-replay replay.cpp replay_float.cpp replay_double.cpp mimo_float.cpp mimo_double.cpp)
target_link_libraries(rcac-replay PRIVATE rcac::core CLI11::CLI11 rcac_warnings)
install(TARGETS rcac-replay)
