find_package(benchmark REQUIRED)
# The scaling cases in one unit per link count (bench_scaling_<n>.cpp): they are most of the
# bench's compile time, and so build in parallel (CONTRIBUTING.md "Benchmarks").
add_executable(flexlink_bench bench_flexlink.cpp bench_derivatives.cpp bench_setup.cpp
                              bench_scaling_1.cpp bench_scaling_2.cpp bench_scaling_3.cpp
                              bench_scaling_4.cpp bench_scaling_5.cpp bench_scaling_6.cpp
                              ${PROJECT_SOURCE_DIR}/tests/counting_allocator.cpp)
target_link_libraries(flexlink_bench PRIVATE flexlink::flexlink flexlink::cvode benchmark::benchmark_main)
target_compile_options(flexlink_bench PRIVATE ${FLEXLINK_WARNING_FLAGS})
# GCC 12 warns inside its own AVX-512 intrinsics under -march=native (avx512fintrin.h, reached
# from Eigen's packet code and Pinocchio's): -W(maybe-)uninitialized from _mm256_undefined_pd
# (GCC bug 105593, fixed in 13) and -Wstringop-overread / -Warray-bounds on masked loads of
# small fixed-size matrices. None of them is in this project's code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(flexlink_bench PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized
                                                -Wno-stringop-overread -Wno-array-bounds)
endif()

# The CLI's runner (src/tools), when the tools are built: BM_CLI_Fig9, and the CLI as a process.
if(TARGET flexlink_runner)
  target_sources(flexlink_bench PRIVATE bench_runner.cpp)
  target_link_libraries(flexlink_bench PRIVATE flexlink_runner)
  target_compile_definitions(flexlink_bench PRIVATE FLEXLINK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             FLEXLINK_CLI_BINARY="$<TARGET_FILE:flexlink_cli>")
  add_dependencies(flexlink_bench flexlink_cli)  # BM_CLI_Process_Fig9_20s runs it
endif()

# Optional peer, never a dependency: Pinocchio (e.g. from the PyPI package `pin`).
find_package(pinocchio QUIET)
if(pinocchio_FOUND)
  message(STATUS "flexlink benchmarks: Pinocchio ${pinocchio_VERSION} found, peer cases enabled")
  target_sources(flexlink_bench PRIVATE bench_pinocchio.cpp)
  target_link_libraries(flexlink_bench PRIVATE pinocchio::pinocchio_headers)
else()
  message(STATUS "flexlink benchmarks: Pinocchio not found, peer cases skipped")
endif()

# The FMU binary's derivative call through FMI against the library's forward dynamics
# (bench_fmu.cpp), when the tools build the FMU binary.
if(TARGET flexlink_fmu)
  add_executable(flexlink_bench_fmu bench_fmu.cpp)
  target_link_libraries(flexlink_bench_fmu PRIVATE flexlink::flexlink benchmark::benchmark
                                                   ${CMAKE_DL_LIBS})
  target_compile_options(flexlink_bench_fmu PRIVATE ${FLEXLINK_WARNING_FLAGS})
  target_compile_definitions(flexlink_bench_fmu PRIVATE
    FLEXLINK_FMU_BINARY="$<TARGET_FILE:flexlink_fmu>" FLEXLINK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(flexlink_bench_fmu flexlink_fmu)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(flexlink_bench_fmu PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized
                                                      -Wno-stringop-overread -Wno-array-bounds)
  endif()
endif()
