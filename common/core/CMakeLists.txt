swarmtrack_add_library(NAME core
  SOURCES src/random.cc src/clock.cc
  DEPS Eigen3::Eigen)
