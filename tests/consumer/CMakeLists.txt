# A controller project that uses an installed flexlink through find_package.
cmake_minimum_required(VERSION 3.16)
project(flexlink_consumer LANGUAGES CXX)
find_package(flexlink 0.1 REQUIRED COMPONENTS cvode)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE flexlink::flexlink flexlink::cvode)
