swarmtrack_add_library(NAME control
  SOURCES src/orbit_controller.cc src/multirotor.cc src/patrol.cc src/vehicle_controller.cc
  DEPS swarmtrack::core)
