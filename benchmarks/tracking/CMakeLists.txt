swarmtrack_add_executable(NAME tracking_benchmarks
  SOURCES tracking_benchmarks.cc
  DEPS swarmtrack::sim swarmtrack::report CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(tracking_benchmarks PRIVATE SWARMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
