# The Python package gearvib: gearvib/__init__.py over two extension modules, _lumped (the lumped
# model; never loads deal.II) and _fem (the FE model and compare; imported on the first FE call).
# The package is assembled in the build tree at ${PROJECT_BINARY_DIR}/python (PYTHONPATH) and
# installed by `cmake --install` under GEARVIB_PYTHON_INSTALL_DIR.
#
# Debian's numpy and pybind11 belong to Debian's python3, so that interpreter is preferred over
# another python3 earlier on PATH (pyenv's, say); -DPython3_EXECUTABLE=… chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the gearvib module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT (Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND))
  message(WARNING "the Python module is not built: it needs python3-dev (${Python3_Development.Module_FOUND}), "
                  "python3-numpy (${Python3_NumPy_FOUND}) and pybind11-dev (${pybind11_FOUND}); run scripts/install-deps.sh "
                  "or configure with -DGEARVIB_BUILD_PYTHON=OFF")
  set(GEARVIB_HAVE_PYTHON OFF PARENT_SCOPE)
  set(GEARVIB_PYTHON_EXECUTABLE_USED "" CACHE INTERNAL "")
  return()
endif()
set(GEARVIB_HAVE_PYTHON ON PARENT_SCOPE)
set(GEARVIB_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
# For scripts/check-install.sh: the interpreter the module was built for.
set(GEARVIB_PYTHON_EXECUTABLE_USED ${Python3_EXECUTABLE} CACHE INTERNAL "")

set(package_dir ${PROJECT_BINARY_DIR}/python/gearvib)
set(GEARVIB_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the Python package gearvib (relative to the prefix)")
set(GEARVIB_PYTHON_INSTALL_DIR ${GEARVIB_PYTHON_INSTALL_DIR} PARENT_SCOPE)

pybind11_add_module(gearvib_python_lumped MODULE src/lumped_module.cpp)
target_link_libraries(gearvib_python_lumped PRIVATE gearvib::lumped)
set_target_properties(gearvib_python_lumped PROPERTIES OUTPUT_NAME _lumped LIBRARY_OUTPUT_DIRECTORY ${package_dir})
set(modules gearvib_python_lumped)
if(GEARVIB_HAVE_FEM)
  pybind11_add_module(gearvib_python_fem MODULE src/fem_module.cpp)
  target_link_libraries(gearvib_python_fem PRIVATE gearvib::studies)
  target_include_directories(gearvib_python_fem SYSTEM PRIVATE ${GEARVIB_DEAL_II_INCLUDE_DIRS})
  set_target_properties(gearvib_python_fem PROPERTIES OUTPUT_NAME _fem LIBRARY_OUTPUT_DIRECTORY ${package_dir})
  list(APPEND modules gearvib_python_fem)
endif()
# The interpreter the modules are built for, for the message of an import that fails elsewhere.
configure_file(gearvib/_build.py.in ${package_dir}/_build.py @ONLY)
# The pure-Python part, copied beside the modules at every build.
add_custom_target(gearvib_python_package ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/gearvib/__init__.py ${package_dir}/__init__.py
  DEPENDS ${modules} VERBATIM)

install(TARGETS ${modules} LIBRARY DESTINATION ${GEARVIB_PYTHON_INSTALL_DIR}/gearvib)
install(FILES gearvib/__init__.py ${package_dir}/_build.py DESTINATION ${GEARVIB_PYTHON_INSTALL_DIR}/gearvib)
