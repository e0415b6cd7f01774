if(NOT TARGET swarmtrack OR NOT TARGET swarmtrack-world OR NOT TARGET swarmtrack_hostile_writer)
  return()
endif()
# A secured swarm against an outsider and an insider (the hostile writer), and the host commands'
# --security (labels security, fault).
swarmtrack_add_test(NAME security_swarm_test
  SOURCES secured_swarm_test.cc
  DEPS nlohmann_json::nlohmann_json
  LABELS security fault TIMEOUT 600)
target_compile_definitions(security_swarm_test PRIVATE
  SWARMTRACK_HOSTILE_PATH="$<TARGET_FILE:swarmtrack_hostile_writer>")
add_dependencies(security_swarm_test swarmtrack swarmtrack_hostile_writer swarmtrack-world swarmtrack-sensing
  swarmtrack-estimator swarmtrack-control)
