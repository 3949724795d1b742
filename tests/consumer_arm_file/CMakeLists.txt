# A project that loads arm files as the CLI does, through the installed arm_file component.
cmake_minimum_required(VERSION 3.16)
project(flexlink_arm_file_consumer LANGUAGES CXX)
find_package(flexlink 0.1 REQUIRED COMPONENTS arm_file)
add_executable(arm_file_consumer main.cpp)
target_link_libraries(arm_file_consumer PRIVATE flexlink::arm_file)
