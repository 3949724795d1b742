find_package(Catch2 2.13 REQUIRED)
include(Catch)

# FLEXLINK_QUICK_TEST_OPTIONS (CMakeLists.txt, scripts/test: -O0) go to the units whose tests run
# in seconds, all but the RUNS_LONG ones below.

add_library(flexlink_catch_main OBJECT catch_main.cpp)
target_link_libraries(flexlink_catch_main PUBLIC Catch2::Catch2)
target_compile_options(flexlink_catch_main PRIVATE ${FLEXLINK_QUICK_TEST_OPTIONS})

# Precompiled headers (flexlink.hpp, the tests' support.hpp, Catch2), one per group of test units
# with the same flags: about 3 s of parsing per unit at -O0. FLEXLINK_TEST_PCH=OFF (and
# CMAKE_DISABLE_PRECOMPILE_HEADERS) parse them in every unit instead.
option(FLEXLINK_TEST_PCH "Precompile the test units' common headers" ON)
if(FLEXLINK_TEST_PCH)
  foreach(group quick long)
    add_library(flexlink_test_pch_${group} OBJECT pch.cpp)
    target_link_libraries(flexlink_test_pch_${group} PRIVATE flexlink::flexlink flexlink::setup
                                                             Catch2::Catch2)
    target_compile_options(flexlink_test_pch_${group} PRIVATE ${FLEXLINK_WARNING_FLAGS})
    target_precompile_headers(flexlink_test_pch_${group} PRIVATE <catch2/catch.hpp> support.hpp)
  endforeach()
  target_compile_options(flexlink_test_pch_quick PRIVATE ${FLEXLINK_QUICK_TEST_OPTIONS})
endif()

# One executable per capability; each test case becomes a ctest test.
# The tests link the separately compiled setup (flexlink::setup), except HEADER_ONLY ones.
# RUNS_LONG: the unit's tests run simulations (minutes at -O0), so it keeps the build type's
# flags only. NO_PCH: the unit defines macros before its first include (a precompiled header
# would come before them).
function(flexlink_add_test name)
  cmake_parse_arguments(ARG "HEADER_ONLY;RUNS_LONG;NO_PCH" "STANDARD" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp $<TARGET_OBJECTS:flexlink_catch_main>)
  target_link_libraries(${name} PRIVATE flexlink::flexlink Catch2::Catch2 ${ARG_LIBS})
  if(NOT ARG_HEADER_ONLY)
    target_link_libraries(${name} PRIVATE flexlink::setup)
  endif()
  target_compile_options(${name} PRIVATE ${FLEXLINK_WARNING_FLAGS})
  if(NOT ARG_RUNS_LONG)
    target_compile_options(${name} PRIVATE ${FLEXLINK_QUICK_TEST_OPTIONS})
  endif()
  if(ARG_STANDARD)
    set_target_properties(${name} PROPERTIES CXX_STANDARD ${ARG_STANDARD} CXX_STANDARD_REQUIRED ON)
  endif()
  if(FLEXLINK_TEST_PCH AND NOT (ARG_HEADER_ONLY OR ARG_NO_PCH OR ARG_STANDARD))
    if(ARG_RUNS_LONG)
      target_precompile_headers(${name} REUSE_FROM flexlink_test_pch_long)
    else()
      target_precompile_headers(${name} REUSE_FROM flexlink_test_pch_quick)
    endif()
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}: ")
endfunction()

flexlink_add_test(test_mode_set RUNS_LONG)
flexlink_add_test(test_arm_dynamics)
flexlink_add_test(test_kinematics)
if(FLEXLINK_WITH_CVODE)
  flexlink_add_test(test_simulation RUNS_LONG LIBS flexlink::cvode)
  flexlink_add_test(test_elastic_joints RUNS_LONG LIBS flexlink::cvode)
endif()
if(FLEXLINK_WITH_CVODE)
  flexlink_add_test(test_gravity LIBS flexlink::cvode)
  flexlink_add_test(test_nonlinear RUNS_LONG LIBS flexlink::cvode)
  flexlink_add_test(test_finite_segment RUNS_LONG LIBS flexlink::cvode)
  flexlink_add_test(test_geometrically_exact RUNS_LONG LIBS flexlink::cvode)
endif()
flexlink_add_test(test_regressor RUNS_LONG)
if(FLEXLINK_WITH_CVODE)
  flexlink_add_test(test_joint_motion RUNS_LONG LIBS flexlink::cvode)
  target_compile_definitions(test_joint_motion PRIVATE FLEXLINK_TEST_CVODE)
else()
  flexlink_add_test(test_joint_motion RUNS_LONG)
endif()
flexlink_add_test(test_derivatives)
flexlink_add_test(test_no_allocation NO_PCH)  # (EIGEN_RUNTIME_NO_MALLOC first)
flexlink_add_test(test_workspace)
flexlink_add_test(test_composite)
flexlink_add_test(test_sincos HEADER_ONLY)
# the same with -mfma where this machine runs FMA code (sinCos's reduction path)
include(CheckCXXSourceRuns)
set(CMAKE_REQUIRED_FLAGS -mfma)
check_cxx_source_runs("#include <cmath>
int main(int argc, char**) { volatile double a = argc; return std::fma(a, a, -1.0) == 0.0 ? 0 : 1; }"
                      FLEXLINK_HOST_RUNS_FMA)
unset(CMAKE_REQUIRED_FLAGS)
if(FLEXLINK_HOST_RUNS_FMA)
  add_executable(test_sincos_fma test_sincos.cpp $<TARGET_OBJECTS:flexlink_catch_main>)
  target_link_libraries(test_sincos_fma PRIVATE flexlink::flexlink Catch2::Catch2)
  target_compile_options(test_sincos_fma PRIVATE ${FLEXLINK_WARNING_FLAGS} -mfma)
  catch_discover_tests(test_sincos_fma TEST_PREFIX "test_sincos_fma: ")
endif()
target_sources(test_no_allocation PRIVATE counting_allocator.cpp)
flexlink_add_test(test_instantiation HEADER_ONLY)  # (and its C++20 build below)
target_compile_definitions(test_instantiation PRIVATE FLEXLINK_PROJECT_VERSION="${PROJECT_VERSION}")
add_executable(test_instantiation_cxx20 test_instantiation.cpp $<TARGET_OBJECTS:flexlink_catch_main>)
target_link_libraries(test_instantiation_cxx20 PRIVATE flexlink::flexlink Catch2::Catch2)
target_compile_options(test_instantiation_cxx20 PRIVATE ${FLEXLINK_WARNING_FLAGS}
                                                ${FLEXLINK_QUICK_TEST_OPTIONS})
set_target_properties(test_instantiation_cxx20 PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON)
target_compile_definitions(test_instantiation_cxx20 PRIVATE FLEXLINK_PROJECT_VERSION="${PROJECT_VERSION}")
catch_discover_tests(test_instantiation_cxx20 TEST_PREFIX "test_instantiation_cxx20: ")

add_test(NAME headers_from_source_tree
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DCXX=${CMAKE_CXX_COMPILER}
                 -DEIGEN=${EIGEN3_INCLUDE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/source_tree
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/source_tree_test.cmake)
if(FLEXLINK_INSTALL AND FLEXLINK_WITH_CVODE)
  add_test(NAME find_package_consumer
           COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer -DGENERATOR=${CMAKE_GENERATOR}
                   -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package_test.cmake)
  # the suite's longest test (five builds): started first, so that it is not the last one left
  set_tests_properties(find_package_consumer PROPERTIES COST 1000)
endif()
if(FLEXLINK_BUILD_TOOLS)
  find_package(nlohmann_json 3.10 REQUIRED)
  flexlink_add_test(test_cli LIBS nlohmann_json::nlohmann_json flexlink_arm_file)
  target_compile_definitions(test_cli PRIVATE FLEXLINK_CLI="$<TARGET_FILE:flexlink_cli>"
                                              FLEXLINK_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
  add_dependencies(test_cli flexlink_cli)
  flexlink_add_test(test_arm_file LIBS flexlink_arm_file)
  target_compile_definitions(test_arm_file PRIVATE FLEXLINK_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
  flexlink_add_test(test_cli_safety LIBS flexlink_arm_file)
  target_compile_definitions(test_cli_safety PRIVATE FLEXLINK_CLI="$<TARGET_FILE:flexlink_cli>"
                                                     FLEXLINK_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
  add_dependencies(test_cli_safety flexlink_cli)
  # The libFuzzer targets (tests/fuzz/fuzz_NAME.cpp): the arm-file reader, the override parser,
  # the sweep-file reader and the torque CSV reader. Each has a replay executable of the inputs
  # the fuzzer found and hand-written hostile ones (each must load or be an InputError), run by
  # ctest; with FLEXLINK_FUZZ (clang only) also the fuzzer, which scripts/sanitize runs for a
  # bounded time.
  function(flexlink_fuzz_target name lib)
    add_executable(fuzz_replay_${name} fuzz/fuzz_${name}.cpp fuzz/replay_main.cpp)
    target_link_libraries(fuzz_replay_${name} PRIVATE ${lib})
    target_compile_options(fuzz_replay_${name} PRIVATE ${FLEXLINK_WARNING_FLAGS})
    if(FLEXLINK_FUZZ)
      add_executable(fuzz_${name} fuzz/fuzz_${name}.cpp)
      target_link_libraries(fuzz_${name} PRIVATE ${lib})
      target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
      target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    endif()
  endfunction()
  flexlink_fuzz_target(arm_file flexlink_arm_file)
  flexlink_fuzz_target(override flexlink_arm_file)
  flexlink_fuzz_target(sweep flexlink_sweep_file)
  flexlink_fuzz_target(csv flexlink_arm_file)
  add_test(NAME fuzz_regressions
           COMMAND fuzz_replay_arm_file ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions
                   ${PROJECT_SOURCE_DIR}/examples)
  add_test(NAME fuzz_regressions_override
           COMMAND fuzz_replay_override ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/overrides)
  add_test(NAME fuzz_regressions_sweep
           COMMAND fuzz_replay_sweep ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/sweeps
                   ${PROJECT_SOURCE_DIR}/examples/sweeps)
  add_test(NAME fuzz_regressions_csv
           COMMAND fuzz_replay_csv ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/csv)
endif()

if(FLEXLINK_BUILD_TOOLS)
  # The README's first command on the suite's own CLI (the demo's Release build of the same
  # target is skipped: it would rebuild the fixed-size runner, minutes on two cores).
  add_test(NAME scripts_demo
           COMMAND bash -c "FLEXLINK_DEMO_CLI='$<TARGET_FILE:flexlink_cli>' FLEXLINK_DEMO_OUT='${CMAKE_CURRENT_BINARY_DIR}/demo-output' '${PROJECT_SOURCE_DIR}/scripts/demo' > '${CMAKE_CURRENT_BINARY_DIR}/demo.log' 2>&1 && grep -q 'Outputs are in ${CMAKE_CURRENT_BINARY_DIR}/demo-output' '${CMAKE_CURRENT_BINARY_DIR}/demo.log' && for f in fig5 fig6 fig7 fig8 fig9 fig10; do test -s '${CMAKE_CURRENT_BINARY_DIR}/demo-output/'$f.csv && test -s '${CMAKE_CURRENT_BINARY_DIR}/demo-output/'$f.png || exit 1; done && test -s '${CMAKE_CURRENT_BINARY_DIR}/demo-output/modes.png' && test -s '${CMAKE_CURRENT_BINARY_DIR}/demo-output/fig9.html'")
  set_tests_properties(scripts_demo PROPERTIES TIMEOUT 1200 LABELS demo)
endif()
flexlink_add_test(test_linearization)
flexlink_add_test(test_generated_kernels)
if(TARGET flexlink_generate_kernels)
  # The committed kernels are what the generator writes from the current expansion.
  add_test(NAME generated_kernels_up_to_date
           COMMAND bash -c "'$<TARGET_FILE:flexlink_generate_kernels>' '${CMAKE_CURRENT_BINARY_DIR}/kernels.hpp' && cmp '${CMAKE_CURRENT_BINARY_DIR}/kernels.hpp' '${PROJECT_SOURCE_DIR}/include/flexlink/arm/generated/kernels.hpp'")
endif()

# Every example of the README and docs/, compiled or run as its marker says (tests/docs).
if(FLEXLINK_BUILD_TOOLS AND FLEXLINK_HAVE_PYTHON)
  add_test(NAME doc_examples
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/tests/docs)
  set_tests_properties(doc_examples PROPERTIES ENVIRONMENT
    "PYTHONPATH=${FLEXLINK_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;FLEXLINK_CLI=$<TARGET_FILE:flexlink_cli>;FLEXLINK_SOURCE=${PROJECT_SOURCE_DIR};FLEXLINK_CXX=${CMAKE_CXX_COMPILER};FLEXLINK_EIGEN=${EIGEN3_INCLUDE_DIR}"
    TIMEOUT 1200)
endif()

# The FMUs of flexlink fmu under FMPy (PyPI, in a virtual environment of the build: tests/fmu).
if(TARGET flexlink_fmu)
  # the binary through its C interface (dlopen), also under scripts/sanitize's ASan and LSan
  add_executable(fmu_lifecycle fmu/fmu_lifecycle.cpp)
  target_link_libraries(fmu_lifecycle PRIVATE ${CMAKE_DL_LIBS})
  target_compile_features(fmu_lifecycle PRIVATE cxx_std_17)
  target_compile_options(fmu_lifecycle PRIVATE ${FLEXLINK_WARNING_FLAGS})
  add_dependencies(fmu_lifecycle flexlink_fmu)
  add_test(NAME fmu_lifecycle COMMAND fmu_lifecycle $<TARGET_FILE:flexlink_fmu>
                                      ${PROJECT_SOURCE_DIR}/examples
                                      ${CMAKE_CURRENT_BINARY_DIR}/fmu_lifecycle_work)
  add_test(NAME fmu COMMAND ${PROJECT_SOURCE_DIR}/tests/fmu/run ${CMAKE_CURRENT_BINARY_DIR}/fmpy-venv)
  set_tests_properties(fmu PROPERTIES ENVIRONMENT
    "FLEXLINK_CLI=$<TARGET_FILE:flexlink_cli>;FLEXLINK_EXAMPLES=${PROJECT_SOURCE_DIR}/examples"
    TIMEOUT 900)
endif()

# The README's Python route, `pip install .`, from a clean clone into a new virtual environment
# (tests/pip/run): a Release build of the module, about 8 minutes on 2 cores, so it has the label
# pip and ./scripts/test runs it with CI=true or FLEXLINK_PIP_TEST=1 (ctest -L pip).
if(EXISTS /usr/bin/python3)
  add_test(NAME pip_install COMMAND ${PROJECT_SOURCE_DIR}/tests/pip/run ${PROJECT_SOURCE_DIR}
                                    ${CMAKE_CURRENT_BINARY_DIR}/pip-install)
  set_tests_properties(pip_install PROPERTIES LABELS pip SKIP_RETURN_CODE 77 TIMEOUT 2400)
endif()

# flexlink animate in a real browser (Debian's chromium, headless; scripts/test installs it).
if(FLEXLINK_BUILD_TOOLS AND FLEXLINK_HAVE_PYTHON)
  add_test(NAME animation_in_browser
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/tests/browser)
  set_tests_properties(animation_in_browser PROPERTIES ENVIRONMENT
    "PYTHONDONTWRITEBYTECODE=1;FLEXLINK_CLI=$<TARGET_FILE:flexlink_cli>;FLEXLINK_EXAMPLES=${PROJECT_SOURCE_DIR}/examples"
    TIMEOUT 600)
endif()

# The Python package's pytest suite, against the built package and the CLI.
if(FLEXLINK_HAVE_PYTHON)
  add_test(NAME python
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python PROPERTIES ENVIRONMENT
    "PYTHONPATH=${FLEXLINK_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;FLEXLINK_CLI=$<TARGET_FILE:flexlink_cli>;FLEXLINK_EXAMPLES=${PROJECT_SOURCE_DIR}/examples;FLEXLINK_EXPECTED_BUILD_TYPE=$<IF:$<CONFIG:>,none,$<CONFIG>>;FLEXLINK_EXPECTED_FLAGS=${FLEXLINK_NATIVE_ARCH}"
    TIMEOUT 900)
endif()
