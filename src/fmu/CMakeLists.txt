# The FMI 2.0 FMU binary that every FMU of `flexlink fmu` carries (binaries/linux64/ID.so),
# portable (never FLEXLINK_NATIVE's flags: it runs wherever the FMU goes): the arm-file reader,
# the library's dynamics and CVODE, exporting only the fmi2* functions. It needs the C and C++
# runtime and yaml-cpp, which the FMU carries beside it (Debian's libyaml-cpp.a is not
# position-independent, so it cannot be linked into a shared object): RUNPATH $ORIGIN.
add_library(flexlink_fmu MODULE fmi2_functions.cpp fmu_instance.cpp fmu_engine.cpp)
set_target_properties(flexlink_fmu PROPERTIES PREFIX "" OUTPUT_NAME flexlink_fmu
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                      BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
# SUNDIALS (Co-Simulation by CVODE) linked statically, ahead of the shared libraries that
# flexlink::cvode brings (then unused and dropped by --as-needed): Debian's archives are
# position-independent.
target_link_libraries(flexlink_fmu PRIVATE SUNDIALS::cvode_static SUNDIALS::nvecserial_static
                      SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static
                      flexlink_arm_file)
target_link_options(flexlink_fmu PRIVATE -Wl,--as-needed
                    -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
set_target_properties(flexlink_fmu PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
target_compile_options(flexlink_fmu PRIVATE ${FLEXLINK_WARNING_FLAGS})

# The writer of FMUs (modelDescription.xml, the zip by libzip), for the CLI and the Python
# module: where the binary is, and the yaml-cpp each FMU carries beside it.
add_library(flexlink_fmu_writer STATIC model_description.cpp fmu_writer.cpp)
target_include_directories(flexlink_fmu_writer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexlink_fmu_writer PUBLIC flexlink_app_base  # (as the runner: native)
                                          PRIVATE PkgConfig::FLEXLINK_LIBZIP)
target_compile_definitions(flexlink_fmu_writer PUBLIC FLEXLINK_WITH_FMU=1 PRIVATE
  FLEXLINK_FMU_BUILD_BINARY="$<TARGET_FILE:flexlink_fmu>"
  FLEXLINK_FMU_INSTALLED_BINARY="${CMAKE_INSTALL_FULL_LIBDIR}/flexlink/flexlink_fmu.so"
  FLEXLINK_FMU_CARRIED_FILE="$<TARGET_FILE:yaml-cpp>"
  FLEXLINK_FMU_CARRIED_SONAME="$<TARGET_SONAME_FILE_NAME:yaml-cpp>")
target_compile_options(flexlink_fmu_writer PRIVATE ${FLEXLINK_WARNING_FLAGS} ${FLEXLINK_NATIVE_FLAGS})
set_target_properties(flexlink_fmu_writer PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_dependencies(flexlink_fmu_writer flexlink_fmu)
if(FLEXLINK_INSTALL)
  install(TARGETS flexlink_fmu LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/flexlink OPTIONAL)
endif()
