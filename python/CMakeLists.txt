# The Python module `splatrig` (pybind11; Debian pybind11-dev, python3-dev, python3-numpy):
# build/python/splatrig.cpython-*.so, importable with PYTHONPATH=build/python; installed into
# SPLATRIG_PYTHON_INSTALL_DIR. pytest tests in python/tests (ctest python.Pytest).
# Debian's interpreter (the one python3-numpy and python3-pytest are for) unless told otherwise
# (-DPython_EXECUTABLE=...): a python3 earlier on PATH (pyenv, a venv) may lack NumPy.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(WARNING "splatrig: pybind11 not found (Debian pybind11-dev): no Python module")
  return()
endif()
# NO_EXTRAS: no LTO or stripping (a quick link; the work is in our static libraries anyway).
pybind11_add_module(splatrig_python MODULE NO_EXTRAS splatrig_python.cpp)
set_target_properties(splatrig_python PROPERTIES OUTPUT_NAME splatrig
                                                 LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(splatrig_python PRIVATE splatrig)
target_compile_definitions(splatrig_python PRIVATE SPLATRIG_VERSION="${PROJECT_VERSION}")
splatrig_warnings(splatrig_python)
add_dependencies(splatrig_python splatrig_ffmpeg)

set(SPLATRIG_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the Python module (relative to the prefix)")
if(SPLATRIG_INSTALL)
  install(TARGETS splatrig_python LIBRARY DESTINATION ${SPLATRIG_PYTHON_INSTALL_DIR})
endif()

if(SPLATRIG_BUILD_TESTS)
  add_test(NAME python.Pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.Pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SPLATRIG_CLI=$<TARGET_FILE:splatrig_cli>"
    SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
