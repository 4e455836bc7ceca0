add_executable(mimo main.cpp)
target_link_libraries(mimo PRIVATE rcac::rcac rcac_warnings)
