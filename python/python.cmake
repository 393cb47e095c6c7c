# Debian's Python (its numpy, cvxopt, pybind11), not the first python3 on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(frugal_python ${CMAKE_SOURCE_DIR}/python/frugal_module.cpp)
target_link_libraries(frugal_python PRIVATE frugal_experiment)
set_target_properties(frugal_python PROPERTIES OUTPUT_NAME frugal LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# <prefix>/lib/python3/dist-packages, Debian's layout for modules of every Python 3 version.
set(FRUGAL_INSTALL_PYTHONDIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING "Python module install dir")
install(TARGETS frugal_python LIBRARY DESTINATION ${FRUGAL_INSTALL_PYTHONDIR})
add_test(NAME python.frugal COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${CMAKE_SOURCE_DIR}/tests/python -v)
set_tests_properties(python.frugal PROPERTIES ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FRUGAL_CLI=$<TARGET_FILE:frugal>" TIMEOUT 900)
add_dependencies(frugal_python frugal)  # the out_dir test compares with the CLI
