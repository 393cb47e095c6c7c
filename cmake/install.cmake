# Install rules and the package files, included at the end of CMakeLists.txt.
#   <prefix>/include/frugal/<layer>/*.hpp    headers, as under src/ (#include "qp/solver.hpp")
#   <prefix>/lib/libfrugal_<layer>.a         the five layers, static
#   <prefix>/lib/libfrugal_<layer>.so.0.1    the same layers, shared (SONAME libfrugal_<layer>.so.0.1,
#                                            RUNPATH $ORIGIN: each finds the layers below it beside itself)
#   <prefix>/bin/frugal                      the CLI (static layers)
#   <prefix>/share/frugal/models             the robots (model::models_dir() finds them at run time)
#   <prefix>/lib/cmake/frugal                find_package(frugal CONFIG): frugal::<layer> (static) and
#                                            frugal::<layer>_shared for qp, model, sim, control, experiment
#   <prefix>/lib/pkgconfig/frugal-qp.pc      the solver for non-CMake builds (shared by default, --static)
include(CMakePackageConfigHelpers)
set(FRUGAL_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/frugal)
set(FRUGAL_INSTALL_MODELS_DIR ${CMAKE_INSTALL_DATADIR}/frugal/models)

# Where an installed frugal looks for its models when nothing else says (see model::models_dir()).
target_compile_definitions(frugal_model_objects PRIVATE
  FRUGAL_INSTALL_MODELS_DIR="${CMAKE_INSTALL_PREFIX}/${FRUGAL_INSTALL_MODELS_DIR}"
  FRUGAL_INSTALL_MODELS_RELDIR="${FRUGAL_INSTALL_MODELS_DIR}")

set(frugal_library_targets)
foreach(layer ${FRUGAL_LAYERS})
  list(APPEND frugal_library_targets frugal_${layer} frugal_${layer}_shared)
endforeach()
install(TARGETS ${frugal_library_targets}
  EXPORT frugalTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS frugal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(layer ${FRUGAL_LAYERS})
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/src/${layer} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/frugal
    FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/models/ DESTINATION ${FRUGAL_INSTALL_MODELS_DIR}
  PATTERN "*.py" EXCLUDE PATTERN "check" EXCLUDE)

install(EXPORT frugalTargets NAMESPACE frugal:: DESTINATION ${FRUGAL_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/frugalConfig.cmake.in
  ${CMAKE_BINARY_DIR}/frugalConfig.cmake INSTALL_DESTINATION ${FRUGAL_INSTALL_CMAKEDIR}
  PATH_VARS FRUGAL_INSTALL_MODELS_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/frugalConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/frugalConfig.cmake ${CMAKE_BINARY_DIR}/frugalConfigVersion.cmake
  DESTINATION ${FRUGAL_INSTALL_CMAKEDIR})

# Eigen's alignment (EIGEN_MAX_ALIGN_BYTES) follows the instruction set: code that shares Eigen objects
# with frugal (a Solver's members are freed by the user's inlined destructor) must be compiled with
# the same flags, so the installed targets carry them.
foreach(t ${frugal_library_targets})
  target_compile_definitions(${t} INTERFACE $<INSTALL_INTERFACE:EIGEN_RUNTIME_NO_MALLOC>)
  if(FRUGAL_NATIVE)
    target_compile_options(${t} INTERFACE $<INSTALL_INTERFACE:-march=native>)
  endif()
endforeach()
if(FRUGAL_NATIVE)
  set(FRUGAL_PC_CFLAGS "-march=native")
endif()

# pkg-config: paths relative to the .pc file's prefix, so that the prefix may move.
file(RELATIVE_PATH FRUGAL_PC_TO_PREFIX ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(${CMAKE_SOURCE_DIR}/cmake/frugal-qp.pc.in ${CMAKE_BINARY_DIR}/frugal-qp.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/frugal-qp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)


# make test: install into a temporary prefix, build examples/ against it, run them (tests/install).
add_test(NAME install.examples COMMAND ${CMAKE_SOURCE_DIR}/tests/install/examples.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(install.examples PROPERTIES TIMEOUT 900)
