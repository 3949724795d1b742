# Generator of include/flexlink/arm/generated/kernels.hpp (a developer tool; not installed): the
# library alone, without the CLI's YAML and JSON dependencies.
if(FLEXLINK_BUILD_GENERATOR)
  add_executable(flexlink_generate_kernels generate_kernels.cpp)
  target_link_libraries(flexlink_generate_kernels PRIVATE flexlink::flexlink flexlink::setup)
  target_compile_options(flexlink_generate_kernels PRIVATE ${FLEXLINK_WARNING_FLAGS})
endif()
if(NOT (FLEXLINK_BUILD_TOOLS OR SKBUILD))
  return()
endif()

find_package(yaml-cpp 0.7 REQUIRED)
set_target_properties(yaml-cpp PROPERTIES IMPORTED_GLOBAL TRUE)  # (the FMU carries it)
find_package(nlohmann_json 3.10 REQUIRED)

# The YAML arm-file reader (flexlink/io/arm_file.hpp), shared by the CLI, its tests and the
# fuzzer, and installed as the component flexlink::arm_file.
add_library(flexlink_arm_file STATIC arm_file.cpp)
add_library(flexlink::arm_file ALIAS flexlink_arm_file)
set_target_properties(flexlink_arm_file PROPERTIES EXPORT_NAME arm_file)
target_link_libraries(flexlink_arm_file PUBLIC flexlink::flexlink flexlink::cvode yaml-cpp)
target_compile_options(flexlink_arm_file PRIVATE ${FLEXLINK_WARNING_FLAGS})
set_target_properties(flexlink_arm_file PROPERTIES POSITION_INDEPENDENT_CODE ON)  # Python module
if(FLEXLINK_INSTALL)
  install(TARGETS flexlink_arm_file EXPORT flexlinkArmFileTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} OPTIONAL)
  install(EXPORT flexlinkArmFileTargets NAMESPACE flexlink::
          DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/flexlink)
endif()

# Scenario runs on the fixed-size types (loaded_arm.hpp) and sweeps (sweep.hpp), shared by the CLI
# and the Python package; internal, not installed.
# FLEXLINK_RUNNER_ALL_SIZES=OFF (the sanitizer build, scripts/sanitize) compiles two of the 13
# fixed sizes: the same template code at a fraction of the build time; other arms run on DynamicArm.
# The shipped examples' sizes (fixed_arms_examples.cpp), which the tests simulate, keep the build
# type's flags; the other sizes (fixed_arms_<links>.cpp) also get FLEXLINK_QUICK_TEST_OPTIONS.
if(FLEXLINK_RUNNER_ALL_SIZES)
  set(fixed_arm_sources fixed_arms_examples.cpp fixed_arms_1.cpp fixed_arms_2.cpp fixed_arms_3.cpp)
  set_source_files_properties(fixed_arms_1.cpp fixed_arms_2.cpp fixed_arms_3.cpp PROPERTIES
                              COMPILE_OPTIONS "${FLEXLINK_QUICK_TEST_OPTIONS}")
else()
  set(fixed_arm_sources fixed_arms_few.cpp)
endif()
# Sweep files alone (sweep.hpp without runSweepCase): for the runner, the fuzzer and the tests.
add_library(flexlink_sweep_file STATIC sweep_file.cpp)
target_include_directories(flexlink_sweep_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexlink_sweep_file PUBLIC flexlink_arm_file)
target_compile_options(flexlink_sweep_file PRIVATE ${FLEXLINK_WARNING_FLAGS})
set_target_properties(flexlink_sweep_file PROPERTIES POSITION_INDEPENDENT_CODE ON)
# What the CLI and the Python module link besides the runner: the arm-file and sweep-file readers
# and the setup. With FLEXLINK_NATIVE (the default) their own copies compiled for this processor,
# like the runner: Eigen's fixed-size types are laid out by the instruction set (their alignment),
# so code compiled with and without -march=native must not share them. The installed components,
# the tests and the FMU binary keep the portable flexlink_arm_file and flexlink::setup.
if(FLEXLINK_NATIVE_FLAGS)
  add_library(flexlink_app_base STATIC arm_file.cpp sweep_file.cpp
                                       ${PROJECT_SOURCE_DIR}/src/setup/arm_setup.cpp)
  target_include_directories(flexlink_app_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(flexlink_app_base PUBLIC flexlink::flexlink flexlink::cvode yaml-cpp)
  target_compile_definitions(flexlink_app_base INTERFACE FLEXLINK_SEPARATE_SETUP)
  target_compile_options(flexlink_app_base PRIVATE ${FLEXLINK_WARNING_FLAGS}
                                                   ${FLEXLINK_NATIVE_FLAGS})
  set_target_properties(flexlink_app_base PROPERTIES POSITION_INDEPENDENT_CODE ON)
else()
  add_library(flexlink_app_base INTERFACE)
  target_link_libraries(flexlink_app_base INTERFACE flexlink_sweep_file flexlink::setup)
endif()
add_library(flexlink_runner STATIC sweep.cpp loaded_arm.cpp animation.cpp ${fixed_arm_sources})
target_include_directories(flexlink_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexlink_runner PUBLIC flexlink_app_base)
target_compile_options(flexlink_runner PRIVATE ${FLEXLINK_WARNING_FLAGS} ${FLEXLINK_NATIVE_FLAGS})
set_target_properties(flexlink_runner PROPERTIES POSITION_INDEPENDENT_CODE ON)

find_package(Threads REQUIRED)
# FMUs (flexlink fmu): the binary they carry (src/fmu) and libzip to write them, when both are
# there; otherwise the command says what is missing.
# (libzip through pkg-config: Debian 12's libzip CMake package needs the zipcmp tools)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(FLEXLINK_LIBZIP QUIET IMPORTED_TARGET GLOBAL libzip)
endif()
if(FLEXLINK_LIBZIP_FOUND)
  add_subdirectory(${PROJECT_SOURCE_DIR}/src/fmu ${CMAKE_CURRENT_BINARY_DIR}/fmu)
endif()
add_executable(flexlink_cli main.cpp command_line.cpp formatting.cpp modes_command.cpp
                            simulate_command.cpp eval_command.cpp sweep_command.cpp
                            animate_command.cpp fmu_command.cpp output.cpp)
if(TARGET flexlink_fmu_writer)
  target_link_libraries(flexlink_cli PRIVATE flexlink_fmu_writer)
endif()
set_target_properties(flexlink_cli PROPERTIES OUTPUT_NAME flexlink)
target_link_libraries(flexlink_cli PRIVATE flexlink_runner nlohmann_json::nlohmann_json
                                           Threads::Threads)
target_compile_options(flexlink_cli PRIVATE ${FLEXLINK_WARNING_FLAGS} ${FLEXLINK_NATIVE_FLAGS})
if(FLEXLINK_INSTALL)
  # OPTIONAL: an install after building only some targets (e.g. the reader) skips the CLI.
  install(TARGETS flexlink_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
endif()
