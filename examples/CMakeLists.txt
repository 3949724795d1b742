# Worked examples; each exits non-zero when its own checks fail, so ctest runs them.
foreach(example pd_controller identification linearization_table gravity_hold)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE flexlink::flexlink flexlink::setup)
  target_compile_options(example_${example} PRIVATE ${FLEXLINK_WARNING_FLAGS})
  if(FLEXLINK_BUILD_TESTS)
    add_test(NAME example_${example} COMMAND example_${example})
  endif()
endforeach()
# (with CVODE: a stiff closed loop of elastic joints)
if(FLEXLINK_WITH_CVODE)
  add_executable(example_elastic_joint_control elastic_joint_control.cpp)
  target_link_libraries(example_elastic_joint_control PRIVATE flexlink::flexlink flexlink::cvode)
  target_compile_options(example_elastic_joint_control PRIVATE ${FLEXLINK_WARNING_FLAGS})
  if(FLEXLINK_BUILD_TESTS)
    add_test(NAME example_elastic_joint_control COMMAND example_elastic_joint_control)
  endif()
endif()

# The Python examples (matplotlib): each draws its figures into python-output/ and asserts its
# headline numbers.
if(FLEXLINK_BUILD_TESTS AND FLEXLINK_HAVE_PYTHON)
  foreach(example paper_arm payload_sweep pd_controller ekf_deflections lqr_vibration
                  elastic_joints)
    add_test(NAME example_python_${example}
             COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/${example}.py
                     ${CMAKE_CURRENT_BINARY_DIR}/python-output)
    set_tests_properties(example_python_${example} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${FLEXLINK_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  endforeach()
endif()
