find_package(benchmark REQUIRED)
file(GLOB _bench CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(_bench)
  add_executable(kerf_microbench ${_bench})
  target_link_libraries(kerf_microbench PRIVATE kerf_output kerf_config kerf_platform kerf_saw kerf_dem kerf_geom benchmark::benchmark kerf_warnings)
endif()
# A fixed workload of intersect() calls for callgrind's instruction counts (bench/README.md).
add_executable(kerf_intersect_calls ${CMAKE_CURRENT_SOURCE_DIR}/callgrind/intersect_calls.cpp)
target_link_libraries(kerf_intersect_calls PRIVATE kerf_geom kerf_warnings)
