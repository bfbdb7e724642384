file(GLOB _app CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(kerf ${_app})
target_link_libraries(kerf PRIVATE kerf_study kerf_io kerf_saw kerf_analysis kerf_slurry kerf_dem kerf_geom CLI11::CLI11 fmt::fmt kerf_warnings)
# `kerf --version` prints the project's version (CMakeLists.txt), the one README.md,
# CHANGELOG.md and CITATION.cff give (tests/app/test_cli_docs.cpp).
target_compile_definitions(kerf PRIVATE KERF_VERSION="${PROJECT_VERSION}")
# `cmake --install build/release` (scripts/setup.sh) puts kerf on the PATH: <prefix>/bin.
install(TARGETS kerf RUNTIME DESTINATION bin)
