find_package(yaml-cpp 0.7 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# The YAML arm-file reader (schema in README.md), shared by the CLI, its tests and the fuzzer.
add_library(flexlink_arm_file STATIC arm_file.cpp)
target_include_directories(flexlink_arm_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexlink_arm_file PUBLIC flexlink::flexlink flexlink::cvode yaml-cpp)
target_compile_options(flexlink_arm_file PRIVATE ${FLEXLINK_WARNING_FLAGS})

add_executable(flexlink_cli main.cpp output.cpp)
set_target_properties(flexlink_cli PROPERTIES OUTPUT_NAME flexlink)
target_link_libraries(flexlink_cli PRIVATE flexlink_arm_file nlohmann_json::nlohmann_json)
target_compile_options(flexlink_cli PRIVATE ${FLEXLINK_WARNING_FLAGS})
if(FLEXLINK_INSTALL)
  install(TARGETS flexlink_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Generator of include/flexlink/arm/generated/kernels.hpp (a developer tool; not installed).
add_executable(flexlink_generate_kernels generate_kernels.cpp)
target_link_libraries(flexlink_generate_kernels PRIVATE flexlink::flexlink)
target_compile_options(flexlink_generate_kernels PRIVATE ${FLEXLINK_WARNING_FLAGS})
