# `swarmtrack launch` of a videography scenario (planner, world, two processes per drone over DDS)
# against `swarmtrack simulate` of the same scenario: equal trajectories and report, on each vendor
# and mixed (domains 221-223); and a real-time flight with loss (domain 224).
if(NOT TARGET swarmtrack-videography-world)
  return()
endif()
swarmtrack_add_test(NAME videography_launch_test
  SOURCES launch_test.cc
  DEPS nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 600)
add_dependencies(videography_launch_test swarmtrack swarmtrack-videography-planner swarmtrack-videography-world
  swarmtrack-videography-sensing swarmtrack-videography-drone)

# Real time with 40 % of the peers' predictions lost: the drones keep their clearance (domain 224;
# ~20 s: a 15 s flight on the wall clock plus start-up, and a 3 s in-process negative control).
swarmtrack_add_test(NAME videography_realtime_loss_test
  SOURCES realtime_loss_test.cc
  DEPS nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 180)
add_dependencies(videography_realtime_loss_test swarmtrack swarmtrack-videography-planner swarmtrack-videography-world
  swarmtrack-videography-sensing swarmtrack-videography-drone)
