# quadcopter: the closed-loop program (docs/quadcopter.md "The quadcopter program").
# Three translation units so that the heavy parts build in parallel and are not rebuilt together:
# flight.cpp (the autopilot templates), main.cpp (CLI11), summary.cpp (nlohmann/json).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(quadcopter main.cpp flight.cpp summary.cpp)
target_link_libraries(quadcopter PRIVATE rcac::rcac CLI11::CLI11 nlohmann_json::nlohmann_json
                                         rcac_warnings)
install(TARGETS quadcopter)
