# The two chameleon services over DDS against the in-process vehicle model (domains 161-163, 166),
# and a chameleon sharing a target with a bearing-only swarm (domain 165).
if(NOT TARGET swarmtrack-chameleon-sensing OR NOT TARGET swarmtrack-chameleon-control)
  return()
endif()
swarmtrack_add_test(NAME chameleon_services_test
  SOURCES chameleon_services_test.cc
  DEPS swarmtrack::chameleon_vehicle swarmtrack::transport swarmtrack::service
  LABELS integration
  TIMEOUT 120)
add_dependencies(chameleon_services_test swarmtrack-chameleon-sensing swarmtrack-chameleon-control swarmtrack
  swarmtrack-world swarmtrack-sensing swarmtrack-estimator swarmtrack-control)

# The launcher script itself (domain 160), Cyclone DDS, OptMinMax.
add_test(NAME chameleon_launcher_script
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_chameleon.sh $<TARGET_FILE_DIR:swarmtrack-chameleon-sensing>
          ${PROJECT_SOURCE_DIR}/scenarios/chameleon/experiment1.toml cyclonedds 160 opt-minmax
          ${CMAKE_CURRENT_BINARY_DIR}/launcher-run)
set_tests_properties(chameleon_launcher_script PROPERTIES LABELS "integration;sanitize_dds" TIMEOUT 60)

# `swarmtrack launch` on a chameleon scenario (domain 164), against the in-process model. Also under
# ASan (sanitize_dds: the chameleon services, ~8 s; the launcher script ~3 s).
swarmtrack_add_test(NAME chameleon_launch_test
  SOURCES launch_test.cc
  DEPS swarmtrack::chameleon_vehicle nlohmann_json::nlohmann_json
  LABELS integration sanitize_dds
  TIMEOUT 60)
add_dependencies(chameleon_launch_test swarmtrack swarmtrack-chameleon-sensing swarmtrack-chameleon-control)
