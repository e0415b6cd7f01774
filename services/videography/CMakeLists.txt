# The videography drones over DDS (Ray et al. 2021, §IV): the shot planner, the world (the car and
# the report) and two processes per drone: its sensing of the target (the prediction over the
# horizon) and its control (the viewpoint MPC + its plant).
# Thin shells around common/videography's step classes (flight_steps.h) and codec (wire.h).
# services/ adds its folders alphabetically, so services/common (swarmtrack::service) comes after
# this one: test the condition services/common builds under; the target resolves at generate time.
if(NOT SWARMTRACK_WITH_DDS OR NOT TARGET swarmtrack::transport)
  return()
endif()
foreach(role planner world sensing drone)
  swarmtrack_add_executable(NAME swarmtrack-videography-${role}
    SOURCES ${role}.cc common.cc
    DEPS swarmtrack::service swarmtrack::videography_wire swarmtrack::videography_scenario CLI11::CLI11
      nlohmann_json::nlohmann_json)
endforeach()
