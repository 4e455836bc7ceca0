add_executable(siso main.cpp)
target_link_libraries(siso PRIVATE rcac::core rcac_warnings)
