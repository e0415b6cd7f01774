# Solve-time benchmarks of the positioning strategies and the §5 experiment runner.
swarmtrack_add_executable(NAME chameleon_bench SOURCES positioning_bench.cc
  DEPS swarmtrack::chameleon benchmark::benchmark nlohmann_json::nlohmann_json)
swarmtrack_add_executable(NAME chameleon_experiments SOURCES experiments.cc
  DEPS swarmtrack::chameleon swarmtrack::chameleon_vehicle tomlplusplus::tomlplusplus CLI11::CLI11)
target_compile_definitions(chameleon_experiments PRIVATE
  SWARMTRACK_CHAMELEON_SCENARIOS="${CMAKE_CURRENT_SOURCE_DIR}/../../scenarios/chameleon")
