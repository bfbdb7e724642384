# The run driver (`kerf run`: config resolution, the run with its outputs, checkpoints and
# signals) is a library of its own, so that the Python module (python/) runs the same code as
# the command line.
add_library(kerf_run STATIC ${CMAKE_CURRENT_SOURCE_DIR}/run_common.cpp)
target_include_directories(kerf_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kerf_run PUBLIC kerf_study kerf_output kerf_config kerf_platform kerf_saw kerf_analysis kerf_slurry kerf_dem kerf_geom CLI11::CLI11 fmt::fmt PRIVATE kerf_warnings)
set_target_properties(kerf_run PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB _app CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _app ${CMAKE_CURRENT_SOURCE_DIR}/run_common.cpp)
add_executable(kerf ${_app})
target_link_libraries(kerf PRIVATE kerf_run kerf_bench kerf_study kerf_output kerf_config kerf_platform kerf_saw kerf_analysis kerf_slurry kerf_dem kerf_geom CLI11::CLI11 fmt::fmt kerf_warnings)
# `kerf --version` and the Python module's kerf.__version__ print the project's version
# (CMakeLists.txt), the one README.md, CHANGELOG.md and CITATION.cff give
# (tests/app/test_cli_docs.cpp).
target_compile_definitions(kerf PRIVATE KERF_VERSION="${PROJECT_VERSION}")
# `cmake --install build/release` (scripts/setup.sh) puts kerf on the PATH: <prefix>/bin.
install(TARGETS kerf RUNTIME DESTINATION bin)
