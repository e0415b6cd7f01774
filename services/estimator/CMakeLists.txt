if(NOT TARGET swarmtrack::service)
  return()
endif()
swarmtrack_add_executable(NAME swarmtrack-estimator
  SOURCES main.cc
  DEPS swarmtrack::service swarmtrack::estimation swarmtrack::sim)
