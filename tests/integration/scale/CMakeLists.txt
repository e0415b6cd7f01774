if(NOT TARGET swarmtrack-world OR NOT TARGET swarmtrack)
  return()
endif()
# Large-swarm launches (91 processes: Cyclone with the scale-tuned settings, Fast DDS through a
# discovery server); alone on the host (RUN_SERIAL): they saturate 2 cores, and other DDS tests
# running meanwhile would slow both.
swarmtrack_add_test(NAME launch_scale_test
  SOURCES scale_test.cc
  DEPS swarmtrack::report nlohmann_json::nlohmann_json
  LABELS scale
  TIMEOUT 420)
set_tests_properties(launch_scale_test PROPERTIES RUN_SERIAL TRUE)
add_dependencies(launch_scale_test swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control swarmtrack-discovery)
