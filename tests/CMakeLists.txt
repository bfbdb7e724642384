find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per folder: tests/<dir>/*.cpp -> test_<dir>, linked only
# against the module it tests (and what that module depends on).
function(kerf_test_dir dir)
  cmake_parse_arguments(KT "NEEDS_EXE" "" "LIBS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT _src)
    return()
  endif()
  add_executable(test_${dir} ${_src})
  target_link_libraries(test_${dir} PRIVATE ${KT_LIBS} GTest::gtest_main kerf_warnings)
  target_include_directories(test_${dir} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${dir} PRIVATE KERF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             KERF_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(KT_NEEDS_EXE)
    add_dependencies(test_${dir} kerf)
    target_compile_definitions(test_${dir} PRIVATE KERF_EXE="$<TARGET_FILE:kerf>")
  endif()
  gtest_discover_tests(test_${dir} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1200)
endfunction()
kerf_test_dir(geom LIBS kerf_geom)
kerf_test_dir(dem LIBS kerf_dem)
kerf_test_dir(slurry LIBS kerf_slurry)
kerf_test_dir(analysis LIBS kerf_analysis)
kerf_test_dir(saw LIBS kerf_saw)
kerf_test_dir(io LIBS kerf_io)
kerf_test_dir(physics LIBS kerf_dem)
kerf_test_dir(study LIBS kerf_study)
kerf_test_dir(process LIBS kerf_io NEEDS_EXE)
kerf_test_dir(app LIBS kerf_io NEEDS_EXE)

# The Python figure scripts are real files (embedded in kerf at build time): each must
# compile. The figure tests (test_io, test_process, test_app) then check what they draw.
file(GLOB _py CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/kerf/*/python/*.py)
add_test(NAME python_scripts_compile COMMAND /usr/bin/python3 -m py_compile ${_py})
set_tests_properties(python_scripts_compile PROPERTIES
                     ENVIRONMENT "PYTHONPYCACHEPREFIX=${PROJECT_BINARY_DIR}/pycache")
