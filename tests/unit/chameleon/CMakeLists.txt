foreach(name camera gimbal geolocation assignment positioning parse)
  swarmtrack_add_test(NAME chameleon_${name}_test SOURCES ${name}_test.cc
    DEPS swarmtrack::chameleon LABELS unit)
endforeach()

# The `swarmtrack position` sub-command, compiled here on its own so that it can be tested
# without the swarmtrack executable (owned elsewhere).
swarmtrack_add_test(NAME chameleon_position_cli_test
  SOURCES position_cli_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/../../../services/swarmtrack/position_command.cc
  DEPS swarmtrack::chameleon CLI11::CLI11 nlohmann_json::nlohmann_json LABELS unit)
target_include_directories(chameleon_position_cli_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../../services/swarmtrack)

# The simulated chameleon vehicle (common/chameleon/vehicle_model.h).
swarmtrack_add_test(NAME chameleon_vehicle_model_test SOURCES vehicle_model_test.cc
  DEPS swarmtrack::chameleon_vehicle LABELS unit)

# The peer lease of the chameleon's positioning process (common/chameleon/peer_leases.h).
swarmtrack_add_test(NAME chameleon_peer_leases_test SOURCES peer_leases_test.cc
  DEPS swarmtrack::chameleon_vehicle LABELS unit)
