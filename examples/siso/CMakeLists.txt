add_executable(siso main.cpp)
target_link_libraries(siso PRIVATE rcac::rcac rcac_warnings)
