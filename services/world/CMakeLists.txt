if(NOT TARGET swarmtrack::service)
  return()
endif()
swarmtrack_add_executable(NAME swarmtrack-world
  SOURCES main.cc
  DEPS swarmtrack::service swarmtrack::sim swarmtrack::target swarmtrack::control CLI11::CLI11)
