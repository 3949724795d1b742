find_package(yaml-cpp 0.7 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

add_executable(flexlink_cli main.cpp arm_file.cpp output.cpp)
set_target_properties(flexlink_cli PROPERTIES OUTPUT_NAME flexlink)
target_link_libraries(flexlink_cli PRIVATE flexlink::flexlink flexlink::cvode yaml-cpp nlohmann_json::nlohmann_json)
target_compile_options(flexlink_cli PRIVATE ${FLEXLINK_WARNING_FLAGS})
if(FLEXLINK_INSTALL)
  install(TARGETS flexlink_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Generator of include/flexlink/arm/generated/kernels.hpp (a developer tool; not installed).
add_executable(flexlink_generate_kernels generate_kernels.cpp)
target_link_libraries(flexlink_generate_kernels PRIVATE flexlink::flexlink)
target_compile_options(flexlink_generate_kernels PRIVATE ${FLEXLINK_WARNING_FLAGS})
