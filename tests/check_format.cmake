# cmake -DCLANG_FORMAT=... -DSOURCE_DIR=... -P check_format.cmake
# Fails, naming the files, when a C++ file under src, app, python, tests or bench differs
# from what clang-format makes of it with the repository's .clang-format (`clang-format
# --dry-run -Werror`). Fix with `clang-format -i FILE`.
file(GLOB_RECURSE _files RELATIVE ${SOURCE_DIR}
     ${SOURCE_DIR}/src/*.cpp ${SOURCE_DIR}/src/*.hpp ${SOURCE_DIR}/app/*.cpp ${SOURCE_DIR}/app/*.hpp
     ${SOURCE_DIR}/python/*.cpp
     ${SOURCE_DIR}/tests/*.cpp ${SOURCE_DIR}/tests/*.hpp ${SOURCE_DIR}/bench/*.cpp
     ${SOURCE_DIR}/bench/*.hpp)
list(SORT _files)
set(_bad "")
foreach(_f IN LISTS _files)
  execute_process(COMMAND ${CLANG_FORMAT} --dry-run -Werror --style=file ${_f}
                  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT _rc EQUAL 0)
    list(APPEND _bad ${_f})
  endif()
endforeach()
list(LENGTH _files _n)
if(_bad)
  list(LENGTH _bad _nbad)
  list(JOIN _bad "\n  " _list)
  message(FATAL_ERROR "${_nbad} of ${_n} files are not clang-formatted "
                      "(clang-format -i FILE):\n  ${_list}")
endif()
message(STATUS "all ${_n} files clang-formatted")
