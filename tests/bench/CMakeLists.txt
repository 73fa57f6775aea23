find_package(benchmark REQUIRED)

add_executable(bench_protocol bench_protocol.cpp)
target_link_libraries(bench_protocol PRIVATE alight::link benchmark::benchmark alight_warnings)
set_target_properties(bench_protocol PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(ALIGHT_BUILD_GROUND)
  add_executable(bench_vision bench_vision.cpp)
  target_link_libraries(bench_vision PRIVATE alight::ground alight::sim_render benchmark::benchmark alight_warnings)
  set_target_properties(bench_vision PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

if(ALIGHT_BUILD_GROUND)
  add_executable(bench_pipeline bench_pipeline.cpp)
  target_link_libraries(bench_pipeline PRIVATE alight::ground alight::sim_render benchmark::benchmark alight_warnings)
  set_target_properties(bench_pipeline PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

add_executable(bench_drone bench_drone.cpp)
target_link_libraries(bench_drone PRIVATE alight_drone benchmark::benchmark alight_warnings)
set_target_properties(bench_drone PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(ALIGHT_BUILD_GROUND)
  add_executable(bench_sim bench_sim.cpp)
  target_link_libraries(bench_sim PRIVATE alight::sim benchmark::benchmark alight_warnings)
  set_target_properties(bench_sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
