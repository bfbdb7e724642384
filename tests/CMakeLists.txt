find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per folder: tests/<dir>/*.cpp -> test_<dir>, linked only
# against the module it tests (and what that module depends on).
#
# Every test runs under ctest with OMP_WAIT_POLICY=passive (idle OpenMP threads sleep
# instead of spinning: on a loaded machine spinning threads multiply the suite's time) and
# a TIMEOUT of 300 s (a test that needs more is too slow: split it). Sanitizer builds
# (KERF_SANITIZE, the asan and debug presets) run the same work 2-30 times slower, so
# they get 3600 s (the grain placement of every example study, 86 s in release as one
# test, took 1927 s under the asan preset on a 2-core machine shared with two runs; it is
# now a test per study).
#
# The `slow` label, by one convention: every gtest suite whose name ends in `Slow` (runs of
# the kerf binary or of the process for more than a few seconds) is labelled `slow`, so
# `ctest -LE slow` runs the fast rest and `ctest -L slow` the end-to-end tests.
#
# FIXTURE name SETUP filter USERS filter (gtest filters of slow suites): the tests matching
# SETUP run once, first (ctest FIXTURES_SETUP); those matching USERS require them
# (FIXTURES_REQUIRED) and read what they wrote instead of redoing it, one at a time
# (RESOURCE_LOCK: some of them run kerf again in that directory).
if(KERF_SANITIZE)
  set(KERF_TEST_TIMEOUT 3600)
else()
  set(KERF_TEST_TIMEOUT 300)
endif()
set(KERF_TEST_PROPERTIES TIMEOUT ${KERF_TEST_TIMEOUT} ENVIRONMENT OMP_WAIT_POLICY=passive)
function(kerf_test_dir dir)
  cmake_parse_arguments(KT "NEEDS_EXE" "FIXTURE;SETUP;USERS" "LIBS" ${ARGN})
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
  set(_slow "*Slow.*")
  if(KT_FIXTURE)
    gtest_discover_tests(test_${dir} TEST_FILTER "${KT_SETUP}" TEST_LIST test_${dir}_setup
                         DISCOVERY_TIMEOUT 60 PROPERTIES ${KERF_TEST_PROPERTIES} LABELS slow
                         FIXTURES_SETUP ${KT_FIXTURE})
    gtest_discover_tests(test_${dir} TEST_FILTER "${KT_USERS}" TEST_LIST test_${dir}_users
                         DISCOVERY_TIMEOUT 60 PROPERTIES ${KERF_TEST_PROPERTIES} LABELS slow
                         FIXTURES_REQUIRED ${KT_FIXTURE} RESOURCE_LOCK ${KT_FIXTURE})
    set(_slow "${_slow}-${KT_SETUP}:${KT_USERS}")
  endif()
  gtest_discover_tests(test_${dir} TEST_FILTER "${_slow}" TEST_LIST test_${dir}_slow
                       DISCOVERY_TIMEOUT 60 PROPERTIES ${KERF_TEST_PROPERTIES} LABELS slow)
  gtest_discover_tests(test_${dir} TEST_FILTER "-*Slow.*" TEST_LIST test_${dir}_fast
                       DISCOVERY_TIMEOUT 60 PROPERTIES ${KERF_TEST_PROPERTIES})
endfunction()
kerf_test_dir(geom LIBS kerf_geom)
kerf_test_dir(dem LIBS kerf_dem)
kerf_test_dir(slurry LIBS kerf_slurry)
kerf_test_dir(analysis LIBS kerf_analysis)
kerf_test_dir(saw LIBS kerf_saw)
kerf_test_dir(platform LIBS kerf_platform)
kerf_test_dir(config LIBS kerf_config)
kerf_test_dir(output LIBS kerf_output)
kerf_test_dir(physics LIBS kerf_dem)
kerf_test_dir(study LIBS kerf_study)
kerf_test_dir(bench LIBS kerf_bench)
kerf_test_dir(process LIBS kerf_output NEEDS_EXE)
kerf_test_dir(app LIBS kerf_output NEEDS_EXE FIXTURE sweep_study SETUP "SweepSetupSlow.*"
              USERS "SweepSlow.*")

# The sources in the repository's style (.clang-format): clang-format --dry-run -Werror over
# src, app, python, tests and bench (tests/check_format.cmake).
find_program(KERF_CLANG_FORMAT NAMES clang-format clang-format-14)
if(KERF_CLANG_FORMAT)
  add_test(NAME Format.SourcesFollowTheRepositoryClangFormat
           COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${KERF_CLANG_FORMAT}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
  set_tests_properties(Format.SourcesFollowTheRepositoryClangFormat PROPERTIES TIMEOUT ${KERF_TEST_TIMEOUT})
else()
  message(STATUS "clang-format not found: the format check is not part of the suite")
endif()

# The Python figure scripts are real files (embedded in kerf at build time): each must
# compile. The figure tests (test_output, test_process, test_app) then check what they draw.
file(GLOB _py CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/kerf/*/python/*.py)
add_test(NAME python_scripts_compile COMMAND /usr/bin/python3 -m py_compile ${_py})
set_tests_properties(python_scripts_compile PROPERTIES
                     ENVIRONMENT "PYTHONPYCACHEPREFIX=${PROJECT_BINARY_DIR}/pycache")

# The analysis scripts of scripts/, each with a test of its own on synthetic runs (those
# that read the run with the Python module get the build's, on PYTHONPATH).
if(KERF_WITH_PYTHON)
  foreach(_script kerf_width_history branch_table sawing_state_table)
    add_test(NAME scripts_${_script}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_${_script}.py)
    set_tests_properties(scripts_${_script} PROPERTIES TIMEOUT ${KERF_TEST_TIMEOUT}
                         ENVIRONMENT "PYTHONPYCACHEPREFIX=${PROJECT_BINARY_DIR}/pycache;PYTHONPATH=${PROJECT_BINARY_DIR}/python")
  endforeach()
endif()
# The shell scripts around the runs (reduced_studies.sh, user_guide_figures.sh), with a
# stand-in kerf executable.
add_test(NAME scripts_study_scripts
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_study_scripts.py)
set_tests_properties(scripts_study_scripts PROPERTIES TIMEOUT ${KERF_TEST_TIMEOUT}
                     ENVIRONMENT "PYTHONPYCACHEPREFIX=${PROJECT_BINARY_DIR}/pycache")
add_test(NAME scripts_front_grains
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_front_grains.py)
set_tests_properties(scripts_front_grains PROPERTIES TIMEOUT ${KERF_TEST_TIMEOUT}
                     ENVIRONMENT "PYTHONPYCACHEPREFIX=${PROJECT_BINARY_DIR}/pycache")
# docs/VALIDATION.md's figures and tables from docs/data/ (numpy and matplotlib), drawn
# into a temporary directory.
add_test(NAME scripts_validation_figures
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_validation_figures.py)
set_tests_properties(scripts_validation_figures PROPERTIES TIMEOUT ${KERF_TEST_TIMEOUT}
                     ENVIRONMENT "PYTHONPYCACHEPREFIX=${PROJECT_BINARY_DIR}/pycache;MPLCONFIGDIR=${PROJECT_BINARY_DIR}/mplconfig")

# The Python module (python/): pytest, one ctest test a file of tests/python/, with the
# build's package on PYTHONPATH and the same build's kerf executable (the tests compare the
# module with the command line). Those that run simulations are labelled slow.
if(KERF_WITH_PYTHON)
  file(GLOB _pytests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(_t ${_pytests})
    get_filename_component(_n ${_t} NAME_WE)
    add_test(NAME python.${_n}
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${_t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.${_n} PROPERTIES TIMEOUT ${KERF_TEST_TIMEOUT} ENVIRONMENT
      "OMP_WAIT_POLICY=passive;PYTHONPATH=${PROJECT_BINARY_DIR}/python;KERF_CLI=$<TARGET_FILE:kerf>;PYTHONPYCACHEPREFIX=${PROJECT_BINARY_DIR}/pycache")
    if(NOT _n STREQUAL "test_config")
      set_tests_properties(python.${_n} PROPERTIES LABELS slow)
    endif()
  endforeach()
endif()
