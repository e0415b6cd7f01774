swarmtrack_add_library(NAME protocol
  SOURCES src/validation.cc src/neighbour_table.cc
  DEPS swarmtrack::core)
