# A project that uses only the header-only core of an installed flexlink (no SUNDIALS needed).
cmake_minimum_required(VERSION 3.16)
project(flexlink_core_consumer LANGUAGES CXX)
find_package(flexlink 0.1 REQUIRED)
add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE flexlink::flexlink)
# The same program with the setup compiled once in setup.cpp (FLEXLINK_SEPARATE_SETUP).
add_executable(core_consumer_separate main.cpp setup.cpp)
target_link_libraries(core_consumer_separate PRIVATE flexlink::flexlink)
target_compile_definitions(core_consumer_separate PRIVATE FLEXLINK_SEPARATE_SETUP)
