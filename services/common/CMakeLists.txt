# Shared plumbing of the swarmtrack services: argument parsing, transport set-up, the lockstep
# participant helper. Needs the DDS transport.
if(NOT SWARMTRACK_WITH_DDS OR NOT TARGET swarmtrack::transport)
  return()
endif()
swarmtrack_add_library(NAME service
  SOURCES src/service.cc src/heartbeat.cc
  DEPS swarmtrack::transport swarmtrack::scenario swarmtrack::control swarmtrack::protocol swarmtrack::sim
    nlohmann_json::nlohmann_json
  PRIVATE_DEPS CLI11::CLI11)
