# The driftflow Python package: python/driftflow/ (pure Python) and the
# _driftflow extension (src/module.cpp, pybind11), assembled in
# <build>/python/driftflow so that PYTHONPATH=<build>/python imports it, and
# installed by `cmake --install` where the interpreter finds it.
# Debian's interpreter, the one python3-numpy and python3-pytest install
# into (a python3 earlier on PATH, such as a pyenv shim, has neither).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
# ... and that interpreter's own headers (FindPython3 may pick another
# installation's from the search path).
if(DEFINED Python3_EXECUTABLE AND NOT DEFINED Python3_INCLUDE_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_paths()['include'])"
    OUTPUT_VARIABLE python_include OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(EXISTS "${python_include}/Python.h")
    set(Python3_INCLUDE_DIR ${python_include})
  endif()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
# pybind11 finds Python on its own: the same interpreter, and its headers.
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python3_FOUND)
  message(STATUS "pybind11 or the Python headers not found: the Python package is not built")
  return()
endif()

pybind11_add_module(_driftflow src/module.cpp src/run_from_python.cpp)
target_link_libraries(_driftflow PRIVATE driftflow::host)
driftflow_warnings(_driftflow)
set(package_dir ${CMAKE_BINARY_DIR}/python/driftflow)
set_target_properties(_driftflow PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  # Installed as <prefix>/lib/pythonX.Y/dist-packages/driftflow/: libdriftflow is in <prefix>/lib.
  INSTALL_RPATH "$ORIGIN/../../..")
file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/driftflow/*.py)
foreach(source IN LISTS package_sources)
  get_filename_component(file ${source} NAME)
  configure_file(${source} ${package_dir}/${file} COPYONLY)
endforeach()

set(DRIFTFLOW_PYTHON_DIR
  "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "where `cmake --install` puts the driftflow Python package (relative to the prefix)")
install(TARGETS _driftflow LIBRARY DESTINATION ${DRIFTFLOW_PYTHON_DIR}/driftflow)
install(FILES ${package_sources} DESTINATION ${DRIFTFLOW_PYTHON_DIR}/driftflow)

# pytest (python3-pytest) on the package in the build tree, with the build's plugins.
add_test(NAME Python.pytest
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(Python.pytest PROPERTIES TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DRIFTFLOW_TEST_PLUGIN_DIR=${DRIFTFLOW_BUILD_PLUGIN_DIR};DRIFTFLOW_CLI=${CMAKE_BINARY_DIR}/bin/driftflow")
add_dependencies(_driftflow array_source array_sink)
