find_package(benchmark REQUIRED)
add_executable(flexlink_bench bench_flexlink.cpp bench_derivatives.cpp bench_setup.cpp
                              ${PROJECT_SOURCE_DIR}/tests/counting_allocator.cpp)
target_link_libraries(flexlink_bench PRIVATE flexlink::flexlink flexlink::cvode benchmark::benchmark_main)
target_compile_options(flexlink_bench PRIVATE ${FLEXLINK_WARNING_FLAGS})

# Optional peer, never a dependency: Pinocchio (e.g. from the PyPI package `pin`).
find_package(pinocchio QUIET)
if(pinocchio_FOUND)
  message(STATUS "flexlink benchmarks: Pinocchio ${pinocchio_VERSION} found, peer cases enabled")
  target_sources(flexlink_bench PRIVATE bench_pinocchio.cpp)
  target_link_libraries(flexlink_bench PRIVATE pinocchio::pinocchio_headers)
else()
  message(STATUS "flexlink benchmarks: Pinocchio not found, peer cases skipped")
endif()
