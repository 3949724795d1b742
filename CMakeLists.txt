cmake_minimum_required(VERSION 3.16)
# The version's only source is include/flexlink/version.hpp (the headers work without a build).
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/flexlink/version.hpp flexlink_version_lines
     REGEX "^#define FLEXLINK_VERSION_")
foreach(part MAJOR MINOR PATCH STRING)
  string(REGEX MATCH "FLEXLINK_VERSION_${part} \"?([0-9.]+)\"?" _ "${flexlink_version_lines}")
  set(flexlink_version_${part} "${CMAKE_MATCH_1}")
endforeach()
set(flexlink_version
    "${flexlink_version_MAJOR}.${flexlink_version_MINOR}.${flexlink_version_PATCH}")
if(NOT flexlink_version STREQUAL flexlink_version_STRING)
  message(FATAL_ERROR "include/flexlink/version.hpp: FLEXLINK_VERSION_STRING "
                      "\"${flexlink_version_STRING}\" is not ${flexlink_version}")
endif()
project(flexlink VERSION ${flexlink_version} LANGUAGES CXX
        DESCRIPTION "Closed-form dynamics of planar multilink flexible robot arms")

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(FLEXLINK_TOP_LEVEL ON)
else()
  set(FLEXLINK_TOP_LEVEL OFF)
endif()

option(FLEXLINK_BUILD_TESTS "Build the ctest suite" ${FLEXLINK_TOP_LEVEL})
option(FLEXLINK_BUILD_TOOLS "Build the flexlink command-line simulator" ${FLEXLINK_TOP_LEVEL})
option(FLEXLINK_BUILD_GENERATOR
       "Build the kernel generator (src/tools/generate_kernels.cpp; needs only the library)"
       ${FLEXLINK_TOP_LEVEL})
option(FLEXLINK_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(FLEXLINK_WITH_CVODE "Provide the SUNDIALS CVODE integrator component" ON)
option(FLEXLINK_INSTALL "Generate the install target" ${FLEXLINK_TOP_LEVEL})
option(FLEXLINK_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(FLEXLINK_FUZZ "Build the libFuzzer target of the arm-file reader (clang)" OFF)
option(FLEXLINK_RUNNER_ALL_SIZES
       "CLI and Python runner: a fixed-size type for every size with a kernel (OFF: 1x3 and 2x2 only)"
       ON)
# Compile options added after the build type's to the units whose code the test suite runs only
# briefly: the test units whose tests run in seconds (all but tests/'s RUNS_LONG ones) and the
# runner's fixed sizes that no shipped example has (src/tools). scripts/test passes -O0: those
# units then compile in about half their -O1 time.
set(FLEXLINK_QUICK_TEST_OPTIONS "" CACHE STRING
    "Compile options of the units that the tests run only briefly (e.g. -O0)")
option(FLEXLINK_BUILD_PYTHON
       "Build the Python package (pybind11, NumPy; on when they are found and the tools are built)"
       ${FLEXLINK_TOP_LEVEL})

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

if(FLEXLINK_WITH_CVODE)
  find_package(SUNDIALS 6.4 REQUIRED)
  # The CVODE wrapper: header-only too, but it links SUNDIALS, so it is its own component.
  add_library(flexlink_cvode INTERFACE)
  add_library(flexlink::cvode ALIAS flexlink_cvode)
  set_target_properties(flexlink_cvode PROPERTIES EXPORT_NAME cvode)
  target_link_libraries(flexlink_cvode INTERFACE flexlink
    SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
    SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
endif()

if(FLEXLINK_TOP_LEVEL)
  set(FLEXLINK_WARNING_FLAGS -Wall -Wextra -Wpedantic)
  if(FLEXLINK_WARNINGS_AS_ERRORS)
    list(APPEND FLEXLINK_WARNING_FLAGS -Werror)
  endif()
endif()

# The binaries that run where they were built (the CLI, its runner, the Python module) are
# compiled for the building processor, as the benchmarks are: FLEXLINK_NATIVE_FLAGS. The headers,
# the arm-file component and the FMU binary (it travels with its FMU) stay portable.
option(FLEXLINK_NATIVE
       "Compile the CLI, its runner and the Python module with -march=native (OFF: portable binaries, e.g. packages or wheels for other machines)"
       ON)
set(FLEXLINK_NATIVE_FLAGS "")
set(FLEXLINK_NATIVE_ARCH "")  # the processor flag alone, as build_info() reports it
if(FLEXLINK_NATIVE)
  include(CheckCXXCompilerFlag)
  include(CheckCXXSourceCompiles)
  check_cxx_compiler_flag(-march=native FLEXLINK_COMPILER_HAS_MARCH_NATIVE)
  if(FLEXLINK_COMPILER_HAS_MARCH_NATIVE)
    set(FLEXLINK_NATIVE_FLAGS -march=native)
    set(FLEXLINK_NATIVE_ARCH -march=native)
    # GCC 12 warns inside its own AVX-512 intrinsics (GCC bug 105593, fixed in 13), reached from
    # Eigen's packet code, on processors with AVX-512 only
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      set(CMAKE_REQUIRED_FLAGS -march=native)
      check_cxx_source_compiles("#ifndef __AVX512F__\n#error no AVX-512\n#endif\nint main() {}"
                                FLEXLINK_NATIVE_HAS_AVX512)
      unset(CMAKE_REQUIRED_FLAGS)
      if(FLEXLINK_NATIVE_HAS_AVX512)
        list(APPEND FLEXLINK_NATIVE_FLAGS -Wno-maybe-uninitialized -Wno-uninitialized
                                          -Wno-stringop-overread -Wno-array-bounds)
      endif()
    endif()
  endif()
  message(STATUS "flexlink: the CLI and the Python module for this processor: ${FLEXLINK_NATIVE_FLAGS}")
endif()

# The separately compiled setup (flexlink/arm/arm_setup.hpp): a static library with the
# size-independent part of Arm's constructor (mode sets, quadrature, the expansion of B).
# Linking flexlink::setup defines FLEXLINK_SEPARATE_SETUP for the user, whose translation
# units then declare that code instead of compiling it (a unit with Arm<2, 2> and forward
# dynamics: docs/architecture.md, "Compile time"). Without it the library stays header-only.
# Used by this project's CLI, Python module and tests; a user of the installed headers does the
# same with one source file of their own (docs/cpp.md, "Compile time").
add_library(flexlink_setup STATIC EXCLUDE_FROM_ALL src/setup/arm_setup.cpp)
add_library(flexlink::setup ALIAS flexlink_setup)
set_target_properties(flexlink_setup PROPERTIES EXPORT_NAME setup POSITION_INDEPENDENT_CODE ON)
target_link_libraries(flexlink_setup PUBLIC flexlink)
target_compile_definitions(flexlink_setup INTERFACE FLEXLINK_SEPARATE_SETUP)
target_compile_options(flexlink_setup PRIVATE ${FLEXLINK_WARNING_FLAGS})

if(FLEXLINK_BUILD_TOOLS OR SKBUILD OR FLEXLINK_BUILD_GENERATOR)
  add_subdirectory(src/tools)
endif()

# The Python package needs the arm-file reader of src/tools, an interpreter with NumPy and
# pybind11 (Debian: python3-dev, python3-numpy, pybind11-dev).
if((FLEXLINK_BUILD_PYTHON AND TARGET flexlink_arm_file) OR SKBUILD)
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module NumPy)
  if(Python_FOUND AND Python_NumPy_FOUND)  # (pybind11's config fails hard without a Python)
    find_package(pybind11 2.10 CONFIG QUIET)
  endif()
  if(Python_FOUND AND Python_NumPy_FOUND AND pybind11_FOUND)
    set(FLEXLINK_PYTHON_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR}/python)
    if(SKBUILD)  # pip install . (scikit-build-core): the wheel's root
      set(FLEXLINK_PYTHON_INSTALL_DIR .)
    elseif(NOT FLEXLINK_PYTHON_INSTALL_DIR)
      # Debian's interpreter reads lib/python3/dist-packages; others their site-packages.
      if(EXISTS /usr/lib/python3/dist-packages AND Python_EXECUTABLE MATCHES "^/usr/bin/")
        set(FLEXLINK_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
      else()
        set(FLEXLINK_PYTHON_INSTALL_DIR
            ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages)
      endif()
    endif()
    add_subdirectory(src/python)
    set(FLEXLINK_HAVE_PYTHON ON)
  else()
    message(STATUS "flexlink: no Python package (needs Python with NumPy and pybind11 2.10; "
                   "found Python ${Python_FOUND}, NumPy ${Python_NumPy_FOUND}, pybind11 ${pybind11_FOUND})")
  endif()
endif()

if(FLEXLINK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()

find_package(Doxygen QUIET)
if(DOXYGEN_FOUND AND FLEXLINK_TOP_LEVEL)  # the guides and the API reference as one site
  configure_file(docs/Doxyfile.in ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(doc COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/doc
                    COMMAND Doxygen::doxygen ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile
                    COMMENT "Doxygen: the site in ${CMAKE_CURRENT_BINARY_DIR}/doc/html")
  if(FLEXLINK_BUILD_TESTS)
    add_test(NAME docs_site
             COMMAND ${CMAKE_COMMAND} -DDOXYGEN=$<TARGET_FILE:Doxygen::doxygen>
                     -DDOXYFILE=${CMAKE_CURRENT_BINARY_DIR}/Doxyfile
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/doc
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/docs_site_test.cmake)
  endif()
elseif(FLEXLINK_TOP_LEVEL AND FLEXLINK_BUILD_TESTS)
  message(WARNING "doxygen not found: no docs_site test (Debian: apt-get install doxygen)")
endif()

if(FLEXLINK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(FLEXLINK_INSTALL)
  install(DIRECTORY include/flexlink DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # The core and the CVODE component in separate export sets, so that a core-only
  # find_package(flexlink) works on a machine without SUNDIALS.
  install(TARGETS flexlink EXPORT flexlinkTargets)
  install(EXPORT flexlinkTargets NAMESPACE flexlink::
          DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/flexlink)
  if(FLEXLINK_WITH_CVODE)
    install(TARGETS flexlink_cvode EXPORT flexlinkCvodeTargets)
    install(EXPORT flexlinkCvodeTargets NAMESPACE flexlink::
            DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/flexlink)
  endif()
  # pkg-config for builds without CMake: the header-only core.
  configure_file(cmake/flexlink.pc.in ${CMAKE_CURRENT_BINARY_DIR}/flexlink.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexlink.pc
          DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)
  configure_package_config_file(cmake/flexlinkConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/flexlinkConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/flexlink)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flexlinkConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexlinkConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/flexlinkConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/flexlink)
endif()
