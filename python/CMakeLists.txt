# col's Python package: the extension module col._col (pybind11) and the pure
# Python parts of python/col/, laid out as build/<preset>/python/col/ so that
# PYTHONPATH=build/<preset>/python python3 -c 'import col' works from the build
# tree, and installed by `cmake --install` (docs/python.md).
#
# Debian's interpreter, not the first python3 on PATH (a pyenv one may lack numpy):
# pass -DPython3_EXECUTABLE=... to use another.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the col module is built for")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 REQUIRED CONFIG)

# A Python extension is a shared object: every col library it links is built
# position-independent (col_pic walks the link graph of col's own targets).
function(col_pic target)
  if(NOT TARGET ${target})
    return()
  endif()
  get_target_property(imported ${target} IMPORTED)
  get_target_property(seen ${target} COL_PIC_SEEN)
  if(imported OR seen)
    return()
  endif()
  set_target_properties(${target} PROPERTIES COL_PIC_SEEN ON)
  get_target_property(type ${target} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  get_target_property(deps ${target} LINK_LIBRARIES)
  get_target_property(ideps ${target} INTERFACE_LINK_LIBRARIES)
  foreach(dep IN LISTS deps ideps)
    if(dep AND NOT dep MATCHES "^\\$<")
      col_pic(${dep})
    endif()
  endforeach()
endfunction()

set(COL_PY_LIBS col_actor_service col_envsim_render col_train_lib col_files)
foreach(lib IN LISTS COL_PY_LIBS)
  col_pic(${lib})
endforeach()

set(COL_PY_DIR ${CMAKE_BINARY_DIR}/python/col)
pybind11_add_module(_col MODULE
  src/module.cc src/convert.cc src/env_bindings.cc src/demo_bindings.cc src/policy_bindings.cc
  src/remote_actor_bindings.cc src/py_environment.cc)
target_link_libraries(_col PRIVATE ${COL_PY_LIBS} Python3::NumPy)
col_warnings(_col)
set_target_properties(_col PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${COL_PY_DIR})

# The pure Python files, copied next to the extension (edits re-run the copy).
file(GLOB COL_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/col/*.py)
foreach(f IN LISTS COL_PY_FILES)
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${COL_PY_DIR}/${n} COPYONLY)
endforeach()

# cmake --install: PREFIX/lib/python3.X/dist-packages/col (Debian's Python
# looks in /usr/local/lib/python3.X/dist-packages), or COL_PYTHON_INSTALL_DIR.
set(COL_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the col package, relative to the prefix")
install(TARGETS _col LIBRARY DESTINATION ${COL_PYTHON_INSTALL_DIR}/col)
install(FILES ${COL_PY_FILES} DESTINATION ${COL_PYTHON_INSTALL_DIR}/col)
