# Python bindings (`import spacehil`): the pybind11 extension _spacehil over the same libraries as
# the CLI, and the pure-Python package around it, both put into <build>/python so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import spacehil"
# works after the build. Built against Debian's interpreter and its pybind11 (python3-pybind11,
# pybind11-dev): the `python3` first on PATH may be another interpreter without numpy.
set(SPACEHIL_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy, scipy, matplotlib, h5py")
set(PYBIND11_FINDPYTHON OFF)
set(PYTHON_EXECUTABLE ${SPACEHIL_PYTHON} CACHE FILEPATH "" FORCE)
find_package(pybind11 2.10 CONFIG REQUIRED)

file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_spacehil MODULE NO_EXTRAS ${_sources})
target_link_libraries(_spacehil PRIVATE spacehil_campaign spacehil_experiment spacehil_validation
  spacehil_io)
target_compile_options(_spacehil PRIVATE -O2)
set_target_properties(_spacehil PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/spacehil)

# The pure-Python part, copied next to the extension at every build.
file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spacehil/*.py)
set(_copied "")
foreach(_f ${_py})
  get_filename_component(_name ${_f} NAME)
  set(_out ${CMAKE_BINARY_DIR}/python/spacehil/${_name})
  add_custom_command(OUTPUT ${_out} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_f} ${_out}
    DEPENDS ${_f})
  list(APPEND _copied ${_out})
endforeach()
add_custom_target(spacehil_python ALL DEPENDS ${_copied} _spacehil)
