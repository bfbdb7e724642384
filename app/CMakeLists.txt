file(GLOB _app CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(kerf ${_app})
target_link_libraries(kerf PRIVATE kerf_study kerf_io kerf_saw kerf_analysis kerf_slurry kerf_dem kerf_geom CLI11::CLI11 fmt::fmt kerf_warnings)
