# The videography drones over DDS (Ray et al. 2021, §IV): the shot planner, the world (the car and
# the report) and two processes per drone: its sensing of the target (the prediction over the
# horizon) and its control (the viewpoint MPC + its plant).
# Thin shells around common/videography's step classes (flight_steps.h) and codec (wire.h).
# services/ adds its folders alphabetically, so services/common (swarmtrack::service) comes after
# this one: test the condition services/common builds under; the target resolves at generate time.
if(NOT SWARMTRACK_WITH_DDS OR NOT TARGET swarmtrack::transport)
  return()
endif()
# What the four share (common.h: arguments, scenario, participant, QoS, the assignment wait),
# compiled once.
add_library(swarmtrack_videography_service STATIC common.cc)
target_link_libraries(swarmtrack_videography_service
  PUBLIC swarmtrack::service swarmtrack::videography_wire swarmtrack::videography_scenario
  PRIVATE CLI11::CLI11)
swarmtrack_target_defaults(swarmtrack_videography_service)
foreach(role planner world sensing drone)
  swarmtrack_add_executable(NAME swarmtrack-videography-${role}
    SOURCES ${role}.cc
    DEPS swarmtrack_videography_service nlohmann_json::nlohmann_json)
endforeach()
