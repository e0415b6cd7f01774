if(NOT TARGET swarmtrack::service)
  return()
endif()
swarmtrack_add_executable(NAME swarmtrack-discovery
  SOURCES main.cc
  DEPS swarmtrack::service CLI11::CLI11)
