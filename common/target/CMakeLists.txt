swarmtrack_add_library(NAME target
  SOURCES src/target_motion.cc
  DEPS swarmtrack::core)
