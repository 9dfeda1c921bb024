# The Python package's tests (pytest, Debian's python3-pytest), run by ctest with the
# interpreter the module was built for. Not in the sanitizer presets (the module is
# not built there: CMakeLists.txt, COL_BUILD_PYTHON).
if(NOT COL_HAVE_PYTHON)
  return()
endif()
file(GLOB COL_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(t IN LISTS COL_PY_TESTS)
  get_filename_component(n ${t} NAME_WE)
  add_test(NAME python_${n}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_${n} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR};COL_BIN_DIR=${CMAKE_BINARY_DIR}/bin;COL_SOURCE_DIR=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1"
    LABELS python TIMEOUT 300)
endforeach()
