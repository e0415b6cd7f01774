# `swarmtrack launch` of a videography scenario (planner, world, one process per drone over DDS)
# against `swarmtrack simulate` of the same scenario: equal trajectories and report, on each vendor
# and mixed (domains 221-223).
if(NOT TARGET swarmtrack-videography-world)
  return()
endif()
swarmtrack_add_test(NAME videography_launch_test
  SOURCES launch_test.cc
  DEPS nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 600)
add_dependencies(videography_launch_test swarmtrack swarmtrack-videography-planner swarmtrack-videography-world
  swarmtrack-videography-drone)
