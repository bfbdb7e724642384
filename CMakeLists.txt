cmake_minimum_required(VERSION 3.25)
project(kerf VERSION 0.6.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(KERF_BUILD_TESTS "Build the test suite" ON)
option(KERF_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(KERF_WITH_MPI "Distribute sweep cases over MPI ranks" ON)
option(KERF_SANITIZE "Build with ASan+UBSan" OFF)
# The Python module is loaded by a Python that has no sanitizer runtime: not in sanitizer builds.
if(KERF_SANITIZE)
  set(_kerf_python_default OFF)
else()
  set(_kerf_python_default ON)
endif()
option(KERF_WITH_PYTHON "Build the Python module kerf (pybind11; python/)" ${_kerf_python_default})

# Dependencies: all from Debian packages, nothing downloaded (see README).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(CLI11 CONFIG REQUIRED)
find_package(ZLIB REQUIRED)  # crc32 of the checkpoint payload
if(KERF_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(KERF_WITH_PYTHON)
  # Debian's interpreter, whose dist-packages hold numpy, pandas and matplotlib (the python3
  # first on PATH may be another one).
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
  find_package(pybind11 CONFIG REQUIRED)
endif()

add_library(kerf_warnings INTERFACE)
target_compile_options(kerf_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
# No fused multiply-adds: a compiler may fuse a*b + c where the target has FMA (-march=...)
# and keep it apart elsewhere, so the same formula would round differently in the scalar and
# the two-lane drift (integrator.cpp) or between builds. Off, every build rounds as written;
# on baseline x86-64 (no FMA) this changes no bit.
target_compile_options(kerf_warnings INTERFACE -ffp-contract=off)
if(KERF_SANITIZE)
  # -fno-sanitize-recover: an undefined-behaviour finding ends the process, so a test
  # that triggers one fails instead of printing a line nobody reads.
  target_compile_options(kerf_warnings INTERFACE -fsanitize=address,undefined
                                                 -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(kerf_warnings INTERFACE -fsanitize=address,undefined)
endif()

include(cmake/KerfModule.cmake)
include(cmake/EmbedText.cmake)
# Dependencies point one way (docs/ARCHITECTURE.md):
#   geom <- dem <- slurry <- saw <- config <- output <- study <- app;  analysis <- saw;
#   platform (files, child processes, cores, the OpenMP team size) <- config;
#   output <- bench <- app.
kerf_module(geom DEPS Eigen3::Eigen)
kerf_module(dem DEPS kerf_geom OpenMP::OpenMP_CXX)
kerf_module(slurry DEPS kerf_dem)
kerf_module(analysis DEPS Eigen3::Eigen)
kerf_module(saw DEPS kerf_dem kerf_slurry kerf_analysis)
kerf_module(platform DEPS fmt::fmt OpenMP::OpenMP_CXX)
kerf_module(config DEPS kerf_saw kerf_platform fmt::fmt PkgConfig::TOMLPP)
kerf_module(output DEPS kerf_config kerf_platform fmt::fmt nlohmann_json::nlohmann_json ZLIB::ZLIB)
kerf_embed_text(kerf_output HEADER kerf/output/python_scripts.hpp NAMESPACE kerf::output::scripts
                FILES src/kerf/output/python/run_figures.py)
# study: `kerf sweep`'s ranks, case runner and aggregation, above output.
kerf_module(study DEPS kerf_output)
kerf_embed_text(kerf_study HEADER kerf/study/python_scripts.hpp NAMESPACE kerf::study::scripts
                FILES src/kerf/study/python/sweep_figures.py)
if(KERF_WITH_MPI AND MPI_CXX_FOUND)
  target_link_libraries(kerf_study PUBLIC MPI::MPI_CXX)
  target_compile_definitions(kerf_study PRIVATE KERF_HAVE_MPI=1)
endif()
# bench: `kerf bench`'s scenes, their timing and report, above output (the checkpoint
# serializer keeps and restores a prepared scene).
kerf_module(bench DEPS kerf_output kerf_platform fmt::fmt nlohmann_json::nlohmann_json)

add_subdirectory(app)
if(KERF_WITH_PYTHON)
  add_subdirectory(python)
endif()
if(KERF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KERF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
