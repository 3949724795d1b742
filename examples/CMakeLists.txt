# Worked examples; each exits non-zero when its own checks fail, so ctest runs them.
foreach(example pd_controller identification linearization_table gravity_hold)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE flexlink::flexlink)
  target_compile_options(example_${example} PRIVATE ${FLEXLINK_WARNING_FLAGS})
  if(FLEXLINK_BUILD_TESTS)
    add_test(NAME example_${example} COMMAND example_${example})
  endif()
endforeach()
