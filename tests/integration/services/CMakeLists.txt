if(NOT TARGET swarmtrack-world OR NOT TARGET swarmtrack)
  return()
endif()
# sanitize_dds: also under ASan+UBSan (deploy/test.sh): swarms on each vendor, mixed and delayed.
swarmtrack_add_test(NAME services_equivalence_test
  SOURCES equivalence_test.cc
  DEPS swarmtrack::sim swarmtrack::scenario nlohmann_json::nlohmann_json
  LABELS integration sanitize_dds
  TIMEOUT 260)
add_dependencies(services_equivalence_test swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control)
swarmtrack_add_test(NAME services_participant_test
  SOURCES participant_test.cc
  DEPS swarmtrack::service
  LABELS integration sanitize_thread)
# In process, and the chameleon and videography services over Cyclone DDS (domain 201); also under
# ASan (sanitize_dds: the beat thread and those six services, ~25 s).
swarmtrack_add_test(NAME services_heartbeat_test
  SOURCES heartbeat_test.cc
  DEPS swarmtrack::service
  LABELS integration sanitize_dds
  TIMEOUT 120)
add_dependencies(services_heartbeat_test swarmtrack-chameleon-sensing swarmtrack-chameleon-control
  swarmtrack-videography-world swarmtrack-videography-planner swarmtrack-videography-sensing
  swarmtrack-videography-drone)
swarmtrack_add_test(NAME services_arguments_test
  SOURCES arguments_test.cc
  DEPS swarmtrack::transport
  LABELS integration sanitize_dds)
add_dependencies(services_arguments_test swarmtrack swarmtrack-estimator swarmtrack-discovery)
# launch --seed / --runs against simulate (domains 175, 176).
swarmtrack_add_test(NAME services_launch_runs_test
  SOURCES launch_runs_test.cc
  DEPS swarmtrack::report nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 200)
add_dependencies(services_launch_runs_test swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control)
