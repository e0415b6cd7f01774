if(NOT TARGET swarmtrack::service)
  return()
endif()
swarmtrack_add_executable(NAME swarmtrack-control
  SOURCES main.cc
  DEPS swarmtrack::service swarmtrack::control swarmtrack::sim)
