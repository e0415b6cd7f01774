# Positioning process of a flying-chameleon vehicle. Needs the DDS services plumbing.
# services/ adds its folders alphabetically, so services/common (swarmtrack::service) comes after
# this one: test the condition services/common builds under; the target resolves at generate time.
if(NOT SWARMTRACK_WITH_DDS OR NOT TARGET swarmtrack::transport)
  return()
endif()
swarmtrack_add_executable(NAME swarmtrack-chameleon-control
  SOURCES main.cc
  DEPS swarmtrack::service swarmtrack::chameleon_vehicle CLI11::CLI11)
