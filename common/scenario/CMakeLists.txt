# The TOML field reader of every scenario file (typed, range-checked fields; unknown keys are
# errors), shared by the bearing-only scenarios here and the chameleon ones (common/chameleon).
swarmtrack_add_library(NAME scenario_fields
  SOURCES src/field_reader.cc
  DEPS swarmtrack::core tomlplusplus::tomlplusplus)

swarmtrack_add_library(NAME scenario
  SOURCES src/scenario.cc
  DEPS swarmtrack::core swarmtrack::target swarmtrack::sensing swarmtrack::estimation swarmtrack::control
  PRIVATE_DEPS swarmtrack::scenario_fields tomlplusplus::tomlplusplus)
