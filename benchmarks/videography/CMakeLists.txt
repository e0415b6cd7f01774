# Shot-assignment ILP: solve time against shots, samples and drones, and a greedy baseline.
swarmtrack_add_executable(NAME videography_bench SOURCES ilp_bench.cc
  DEPS swarmtrack::videography_scenario CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(videography_bench PRIVATE SWARMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Viewpoint MPC per step (N = 20) on the paper's flight, and the in-process flight's speed.
swarmtrack_add_executable(NAME videography_mpc_bench SOURCES mpc_bench.cc
  DEPS swarmtrack::videography_scenario CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(videography_mpc_bench PRIVATE SWARMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
