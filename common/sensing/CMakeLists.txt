swarmtrack_add_library(NAME sensing
  SOURCES src/bearing_camera.cc
  DEPS swarmtrack::core)
