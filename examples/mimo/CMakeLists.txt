add_executable(mimo main.cpp)
target_link_libraries(mimo PRIVATE rcac::core rcac_warnings)
