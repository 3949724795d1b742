cmake_minimum_required(VERSION 3.16)
project(flexlink VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Closed-form dynamics of planar multilink flexible robot arms")

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(FLEXLINK_TOP_LEVEL ON)
else()
  set(FLEXLINK_TOP_LEVEL OFF)
endif()

option(FLEXLINK_BUILD_TESTS "Build the ctest suite" ${FLEXLINK_TOP_LEVEL})
option(FLEXLINK_BUILD_TOOLS "Build the flexlink command-line simulator" ${FLEXLINK_TOP_LEVEL})
option(FLEXLINK_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(FLEXLINK_WITH_CVODE "Provide the SUNDIALS CVODE integrator component" ON)
option(FLEXLINK_INSTALL "Generate the install target" ${FLEXLINK_TOP_LEVEL})
option(FLEXLINK_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(FLEXLINK_FUZZ "Build the libFuzzer target of the arm-file reader (clang)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)

# Header-only core: beam modes, arm model, dynamics, kinematics, RK4.
add_library(flexlink INTERFACE)
add_library(flexlink::flexlink ALIAS flexlink)
target_include_directories(flexlink INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(flexlink INTERFACE Eigen3::Eigen Boost::headers)
target_compile_features(flexlink INTERFACE cxx_std_17)

set(FLEXLINK_EXPORTED_TARGETS flexlink)
if(FLEXLINK_WITH_CVODE)
  find_package(SUNDIALS 6.4 REQUIRED)
  # The CVODE wrapper: header-only too, but it links SUNDIALS, so it is its own component.
  add_library(flexlink_cvode INTERFACE)
  add_library(flexlink::cvode ALIAS flexlink_cvode)
  set_target_properties(flexlink_cvode PROPERTIES EXPORT_NAME cvode)
  target_link_libraries(flexlink_cvode INTERFACE flexlink
    SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
    SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
  list(APPEND FLEXLINK_EXPORTED_TARGETS flexlink_cvode)
endif()

if(FLEXLINK_TOP_LEVEL)
  set(FLEXLINK_WARNING_FLAGS -Wall -Wextra -Wpedantic)
  if(FLEXLINK_WARNINGS_AS_ERRORS)
    list(APPEND FLEXLINK_WARNING_FLAGS -Werror)
  endif()
endif()

if(FLEXLINK_BUILD_TOOLS)
  add_subdirectory(src/tools)
endif()

if(FLEXLINK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()

if(FLEXLINK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(FLEXLINK_INSTALL)
  install(DIRECTORY include/flexlink DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS ${FLEXLINK_EXPORTED_TARGETS} EXPORT flexlinkTargets)
  install(EXPORT flexlinkTargets NAMESPACE flexlink::
          DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/flexlink)
  configure_package_config_file(cmake/flexlinkConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/flexlinkConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/flexlink)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flexlinkConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexlinkConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/flexlinkConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/flexlink)
endif()
