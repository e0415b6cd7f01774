if(NOT TARGET swarmtrack::service)
  return()
endif()
swarmtrack_add_executable(NAME swarmtrack-sensing
  SOURCES main.cc
  DEPS swarmtrack::service swarmtrack::sensing swarmtrack::sim)
