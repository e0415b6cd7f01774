swarmtrack_add_library(NAME protocol
  SOURCES src/validation.cc src/neighbour_table.cc src/admission.cc src/videography_validation.cc
  DEPS swarmtrack::core)
