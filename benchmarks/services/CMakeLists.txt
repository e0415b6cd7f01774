# Benchmarks of the distributed run (consensus round vs raw round trip, lockstep speed vs simulate,
# discovery time). Runs `swarmtrack launch` / `simulate` and swarmtrack_dds_latency from the build.
if(NOT TARGET swarmtrack-world OR NOT TARGET swarmtrack_dds_latency)
  return()
endif()
add_executable(swarmtrack_services_bench services_bench.cc)
target_link_libraries(swarmtrack_services_bench PRIVATE swarmtrack::report CLI11::CLI11 nlohmann_json::nlohmann_json)
swarmtrack_target_defaults(swarmtrack_services_bench)
target_compile_definitions(swarmtrack_services_bench PRIVATE
  SWARMTRACK_BENCH_BIN_DIR="${PROJECT_BINARY_DIR}/bin" SWARMTRACK_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(swarmtrack_services_bench swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control swarmtrack_dds_latency)

# Soak: memory of every process of a long lockstep run (issue 13, bounded memory).
add_executable(swarmtrack_soak_bench soak_bench.cc)
target_link_libraries(swarmtrack_soak_bench PRIVATE nlohmann_json::nlohmann_json)
swarmtrack_target_defaults(swarmtrack_soak_bench)
target_compile_definitions(swarmtrack_soak_bench PRIVATE
  SWARMTRACK_BENCH_BIN_DIR="${PROJECT_BINARY_DIR}/bin" SWARMTRACK_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(swarmtrack_soak_bench swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control)

# Recorder cost (issue 10): file size per vehicle-minute and the recorder's CPU share at 12 vehicles.
add_executable(swarmtrack_recorder_bench recorder_bench.cc)
target_link_libraries(swarmtrack_recorder_bench PRIVATE swarmtrack::report CLI11::CLI11 nlohmann_json::nlohmann_json)
swarmtrack_target_defaults(swarmtrack_recorder_bench)
target_compile_definitions(swarmtrack_recorder_bench PRIVATE
  SWARMTRACK_BENCH_BIN_DIR="${PROJECT_BINARY_DIR}/bin" SWARMTRACK_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(swarmtrack_recorder_bench swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control)
