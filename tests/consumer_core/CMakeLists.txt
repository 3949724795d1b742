# A project that uses only the header-only core of an installed flexlink (no SUNDIALS needed).
cmake_minimum_required(VERSION 3.16)
project(flexlink_core_consumer LANGUAGES CXX)
find_package(flexlink 0.1 REQUIRED)
add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE flexlink::flexlink)
