swarmtrack_add_library(NAME scenario
  SOURCES src/scenario.cc src/field_reader.cc
  DEPS swarmtrack::core swarmtrack::target swarmtrack::sensing swarmtrack::estimation swarmtrack::control
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
