swarmtrack_add_library(NAME core
  SOURCES src/random.cc
  DEPS Eigen3::Eigen)
