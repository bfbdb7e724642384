# The Python module `kerf`: the package python/kerf/ (pandas, matplotlib) around the
# compiled kerf._core, built from the same libraries as the command line. In the build
# tree it is assembled in <build>/python/kerf/ (PYTHONPATH=<build>/python); `cmake
# --install` (component python, scripts/setup.sh) puts it into Debian's python3.
set(KERF_PY_DIR ${PROJECT_BINARY_DIR}/python/kerf)
# NO_EXTRAS: no link-time optimisation (the core is linked as the executable links it) and
# no stripping.
pybind11_add_module(kerf_python MODULE NO_EXTRAS core.cpp)
set_target_properties(kerf_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${KERF_PY_DIR})
target_link_libraries(kerf_python PRIVATE kerf_run kerf_warnings)
target_compile_definitions(kerf_python PRIVATE KERF_VERSION="${PROJECT_VERSION}")

# The pure-Python files, copied next to _core; kerf.sweep runs the kerf executable, linked
# as kerf/bin/kerf (a copy of it when installed), so that the package and the cases it
# runs are one build.
file(GLOB _kerf_py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kerf/*.py)
set(_kerf_py_out)
foreach(_f ${_kerf_py})
  get_filename_component(_n ${_f} NAME)
  add_custom_command(OUTPUT ${KERF_PY_DIR}/${_n} DEPENDS ${_f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_f} ${KERF_PY_DIR}/${_n})
  list(APPEND _kerf_py_out ${KERF_PY_DIR}/${_n})
endforeach()
add_custom_target(kerf_python_files ALL DEPENDS ${_kerf_py_out})
add_custom_command(TARGET kerf_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${KERF_PY_DIR}/bin
                   COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:kerf> ${KERF_PY_DIR}/bin/kerf)
add_dependencies(kerf_python kerf kerf_python_files)

# Debian's site directory of /usr/bin/python3 (/usr/local/lib/python3.X/dist-packages).
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import site; print(site.getsitepackages()[0])"
                OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(KERF_PYTHON_INSTALL_DIR ${_site} CACHE PATH "where cmake --install puts the Python package kerf")
install(TARGETS kerf_python LIBRARY DESTINATION ${KERF_PYTHON_INSTALL_DIR}/kerf COMPONENT python)
install(FILES ${_kerf_py} DESTINATION ${KERF_PYTHON_INSTALL_DIR}/kerf COMPONENT python)
install(PROGRAMS $<TARGET_FILE:kerf> DESTINATION ${KERF_PYTHON_INSTALL_DIR}/kerf/bin COMPONENT python)
