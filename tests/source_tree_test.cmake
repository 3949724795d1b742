# The header-only core straight from the source tree, as docs/cpp.md says: no configure, no
# install, only -I include (and Eigen's and Boost's directories):
#   c++ -std=c++17 -I flexlink/include -I /usr/include/eigen3 app.cpp
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${CXX}" -std=c++17 -O0 -I "${ROOT}/include" -I "${EIGEN}"
                        "${ROOT}/tests/consumer_core/main.cpp" -o "${WORK}/app"
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the headers do not compile from the source tree alone (${rc})")
endif()
execute_process(COMMAND "${WORK}/app" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the program built from the source tree failed (${rc})")
endif()
