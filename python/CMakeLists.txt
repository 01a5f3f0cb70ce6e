# python/: `import lfo` (pybind11). Built by the default build when pybind11 and the Python
# headers are found, skipped with a message otherwise. The package is assembled in
# BUILD/python/lfo/ (tests run it from there) and installed under LFO_PYTHON_INSTALL_DIR.
# The interpreter is Debian's /usr/bin/python3 (the one with numpy, matplotlib, h5py) unless
# Python_EXECUTABLE says otherwise.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "lfo: the Python module (import lfo) is skipped: needs pybind11 and the Python headers "
                 "(Debian: apt-get install pybind11-dev python3-dev; .ci/install-deps.sh installs them)")
  set(LFO_PYTHON_BUILT OFF PARENT_SCOPE)
  return()
endif()
set(LFO_PYTHON_BUILT ON PARENT_SCOPE)
set(LFO_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

set(_pkg ${PROJECT_BINARY_DIR}/python/lfo)
pybind11_add_module(lfo_python MODULE src/module.cpp)
set_target_properties(lfo_python PROPERTIES OUTPUT_NAME _lfo LIBRARY_OUTPUT_DIRECTORY ${_pkg})
target_link_libraries(lfo_python PRIVATE lfo::run HDF5::HDF5 lfo_warnings lfo_version)
# pybind11's headers are not -Wshadow/-Wconversion clean: theirs are system headers here.
target_include_directories(lfo_python SYSTEM PRIVATE ${pybind11_INCLUDE_DIRS})

# The pure-Python half, copied beside the compiled one at build time.
file(GLOB _lfo_py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lfo/*.py)
set(_copied "")
foreach(_f ${_lfo_py})
  get_filename_component(_n ${_f} NAME)
  add_custom_command(OUTPUT ${_pkg}/${_n} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_f} ${_pkg}/${_n} DEPENDS ${_f})
  list(APPEND _copied ${_pkg}/${_n})
endforeach()
add_custom_target(lfo_python_files ALL DEPENDS ${_copied})
add_dependencies(lfo_python lfo_python_files)

# Where `cmake --install --prefix P` puts the package: P/lib/python3.X/dist-packages/lfo (on the
# path of Debian's python3 for P = /usr/local; else PYTHONPATH=P/lib/python3.X/dist-packages).
set(LFO_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages" CACHE STRING
    "Install folder of the Python package, relative to the prefix")
install(TARGETS lfo_python LIBRARY DESTINATION ${LFO_PYTHON_INSTALL_DIR}/lfo)
install(FILES ${_lfo_py} DESTINATION ${LFO_PYTHON_INSTALL_DIR}/lfo)
