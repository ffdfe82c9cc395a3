# The Python module `dynchan`: the pure-Python package under python/dynchan/ around the extension
# dynchan._core (pybind11, python/core.cpp). Built for DYNCHAN_PYTHON (Debian's /usr/bin/python3 by
# default, not whatever python3 is first on PATH), skipped with a note when its headers
# (python3-dev) or pybind11 (pybind11-dev) are missing. The build tree's package is
# ${PROJECT_BINARY_DIR}/python/dynchan (PYTHONPATH=build/python); `cmake --install` puts it under
# PREFIX/${DYNCHAN_PYTHON_INSTALL_DIR}.
set(Python_EXECUTABLE ${DYNCHAN_PYTHON})
find_package(Python 3.9 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "dynchan: no Python module (needs python3-dev and pybind11-dev for ${DYNCHAN_PYTHON})")
  return()
endif()
message(STATUS "dynchan: Python module for ${Python_EXECUTABLE} (${Python_VERSION}), pybind11 ${pybind11_VERSION}")

set(DYNCHAN_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "Build tree's PYTHONPATH entry")
set(DYNCHAN_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
    CACHE STRING "Where cmake --install puts the dynchan package, relative to the prefix")

# NO_EXTRAS: no link-time optimisation (a minute of linking on a shared 2-core machine for nothing measurable).
pybind11_add_module(dynchan_python MODULE NO_EXTRAS core.cpp sim.cpp)
set_target_properties(dynchan_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${DYNCHAN_PYTHON_BUILD_DIR}/dynchan)
target_link_libraries(dynchan_python PRIVATE dynchan::bench dynchan::results dynchan::io)
target_compile_options(dynchan_python PRIVATE -Wall -Wextra)

# The pure-Python files are copied beside the extension at build time (so that an edit is picked up
# by the next build, and the build tree imports as the installed package does).
file(GLOB dynchan_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dynchan/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/dynchan/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/dynchan/py.typed)
set(dynchan_python_copies)
foreach(src IN LISTS dynchan_python_sources)
  get_filename_component(file ${src} NAME)
  set(copy ${DYNCHAN_PYTHON_BUILD_DIR}/dynchan/${file})
  add_custom_command(OUTPUT ${copy} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${copy} DEPENDS ${src} VERBATIM)
  list(APPEND dynchan_python_copies ${copy})
endforeach()
add_custom_target(dynchan_python_files ALL DEPENDS ${dynchan_python_copies})
add_dependencies(dynchan_python dynchan_python_files)

if(DYNCHAN_INSTALL)
  install(TARGETS dynchan_python LIBRARY DESTINATION ${DYNCHAN_PYTHON_INSTALL_DIR}/dynchan)
  install(FILES ${dynchan_python_copies} DESTINATION ${DYNCHAN_PYTHON_INSTALL_DIR}/dynchan)
endif()
