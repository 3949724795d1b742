# The Python package flexlink: the pybind11 extension flexlink._flexlink and the pure-Python
# modules of python/flexlink, assembled in ${CMAKE_BINARY_DIR}/python/flexlink so that
# PYTHONPATH=${CMAKE_BINARY_DIR}/python imports the built package.
pybind11_add_module(flexlink_python module.cpp)
set_target_properties(flexlink_python PROPERTIES
  OUTPUT_NAME _flexlink
  LIBRARY_OUTPUT_DIRECTORY ${FLEXLINK_PYTHON_BUILD_DIR}/flexlink)
target_link_libraries(flexlink_python PRIVATE flexlink_runner)
target_compile_options(flexlink_python PRIVATE ${FLEXLINK_WARNING_FLAGS} ${FLEXLINK_NATIVE_FLAGS})
if(TARGET flexlink_fmu_writer)  # flexlink.export_fmu (src/fmu/fmu_writer.hpp)
  target_link_libraries(flexlink_python PRIVATE flexlink_fmu_writer)
endif()
target_compile_definitions(flexlink_python PRIVATE
  FLEXLINK_PYTHON_BUILD_TYPE="$<IF:$<CONFIG:>,none,$<CONFIG>>"
  FLEXLINK_PYTHON_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  FLEXLINK_PYTHON_FLAGS="${FLEXLINK_NATIVE_ARCH}")

file(GLOB FLEXLINK_PYTHON_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/python/flexlink/*.py ${PROJECT_SOURCE_DIR}/python/flexlink/*.pyi
     ${PROJECT_SOURCE_DIR}/python/flexlink/py.typed)
set(FLEXLINK_PYTHON_COPIES)
foreach(source ${FLEXLINK_PYTHON_SOURCES})
  get_filename_component(name ${source} NAME)
  set(copy ${FLEXLINK_PYTHON_BUILD_DIR}/flexlink/${name})
  add_custom_command(OUTPUT ${copy} COMMAND ${CMAKE_COMMAND} -E copy ${source} ${copy}
                     DEPENDS ${source} COMMENT "flexlink Python package: ${name}")
  list(APPEND FLEXLINK_PYTHON_COPIES ${copy})
endforeach()
add_custom_target(flexlink_python_sources ALL DEPENDS ${FLEXLINK_PYTHON_COPIES})
add_dependencies(flexlink_python flexlink_python_sources)

if(FLEXLINK_INSTALL OR SKBUILD)
  install(TARGETS flexlink_python LIBRARY DESTINATION ${FLEXLINK_PYTHON_INSTALL_DIR}/flexlink OPTIONAL)
  install(FILES ${FLEXLINK_PYTHON_SOURCES} DESTINATION ${FLEXLINK_PYTHON_INSTALL_DIR}/flexlink)
endif()
