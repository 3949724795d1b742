# Installs flexlink exactly as the README says (a fresh configure of the source tree with the
# README's options, then cmake --install), then builds and runs against the installed package:
# the CVODE consumer, a core-only consumer with SUNDIALS hidden, the arm-file reader component
# and a pkg-config build.
file(REMOVE_RECURSE "${WORK}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(rc)
    string(REPLACE ";" " " shown "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${shown}")
  endif()
endfunction()
# The consumers (and the reader's Release build) are built by the test build's compiler at -O0:
# what is checked is that they configure, compile, link and run against the installed package,
# not how fast they run, and -O0 compiles them in about half the time of -O1.
set(consumer_flags "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_CXX_FLAGS_RELEASE=-O0 -DNDEBUG")
# README: cmake -S . -B build-install -DFLEXLINK_BUILD_TESTS=OFF -DFLEXLINK_BUILD_TOOLS=OFF
#         cmake --install build-install --prefix /your/prefix
run("${CMAKE_COMMAND}" -S "${ROOT}" -B "${WORK}/build-install" -G "${GENERATOR}"
    -DFLEXLINK_BUILD_TESTS=OFF -DFLEXLINK_BUILD_TOOLS=OFF)
run("${CMAKE_COMMAND}" --install "${WORK}/build-install" --prefix "${WORK}/prefix")

run("${CMAKE_COMMAND}" -S "${ROOT}/tests/consumer" -B "${WORK}/consumer" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${WORK}/prefix" -DCMAKE_BUILD_TYPE=Release
    ${consumer_flags})
run("${CMAKE_COMMAND}" --build "${WORK}/consumer")
run("${WORK}/consumer/consumer")

run("${CMAKE_COMMAND}" -S "${ROOT}/tests/consumer_core" -B "${WORK}/core" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${WORK}/prefix" -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_DISABLE_FIND_PACKAGE_SUNDIALS=TRUE ${consumer_flags})
run("${CMAKE_COMMAND}" --build "${WORK}/core")
run("${WORK}/core/core_consumer")
run("${WORK}/core/core_consumer_separate")

# docs/cpp.md ("From CMake"): cmake -S . -B build-install -DCMAKE_BUILD_TYPE=Release -DFLEXLINK_BUILD_TESTS=OFF
#         cmake --build build-install --target flexlink_arm_file   (the reader without the CLI)
#         cmake --install build-install --prefix /your/prefix
run("${CMAKE_COMMAND}" -S "${ROOT}" -B "${WORK}/build-reader" -G "${GENERATOR}"
    -DCMAKE_BUILD_TYPE=Release -DFLEXLINK_BUILD_TESTS=OFF ${consumer_flags})
run("${CMAKE_COMMAND}" --build "${WORK}/build-reader" --target flexlink_arm_file)
run("${CMAKE_COMMAND}" --install "${WORK}/build-reader" --prefix "${WORK}/prefix-reader")
run("${CMAKE_COMMAND}" -S "${ROOT}/tests/consumer_arm_file" -B "${WORK}/reader" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${WORK}/prefix-reader" -DCMAKE_BUILD_TYPE=Release ${consumer_flags})
run("${CMAKE_COMMAND}" --build "${WORK}/reader")
run("${WORK}/reader/arm_file_consumer" "${ROOT}/examples/de_luca_siciliano_1991.yaml")

# pkg-config: the same program with the flags of the installed flexlink.pc.
set(ENV{PKG_CONFIG_PATH} "${WORK}/prefix/share/pkgconfig")
execute_process(COMMAND pkg-config --cflags flexlink RESULT_VARIABLE rc OUTPUT_VARIABLE cflags
                OUTPUT_STRIP_TRAILING_WHITESPACE)
if(rc)
  message(FATAL_ERROR "pkg-config --cflags flexlink failed")
endif()
separate_arguments(cflags UNIX_COMMAND "${cflags}")
run("${CXX}" ${cflags} -O0 "${ROOT}/tests/consumer_core/main.cpp" -o "${WORK}/pc_consumer")
run("${WORK}/pc_consumer")
