if(NOT TARGET swarmtrack-world OR NOT TARGET swarmtrack)
  return()
endif()
# A large-swarm launch (91 processes, the scale-tuned Cyclone settings); alone on the host
# (RUN_SERIAL): it saturates 2 cores, and other DDS tests running meanwhile would slow both.
swarmtrack_add_test(NAME launch_scale_test
  SOURCES scale_test.cc
  DEPS swarmtrack::report nlohmann_json::nlohmann_json
  LABELS scale
  TIMEOUT 180)
set_tests_properties(launch_scale_test PROPERTIES RUN_SERIAL TRUE)
add_dependencies(launch_scale_test swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control)
