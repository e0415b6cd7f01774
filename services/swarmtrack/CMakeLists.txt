set(swarmtrack_cli_deps swarmtrack::sim swarmtrack::report swarmtrack::scenario CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET swarmtrack_chameleon)
  list(APPEND swarmtrack_cli_deps swarmtrack::chameleon)
endif()
swarmtrack_add_executable(NAME swarmtrack
  SOURCES main.cc simulate_command.cc position_command.cc
  DEPS ${swarmtrack_cli_deps})
