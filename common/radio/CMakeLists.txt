# The emulated radio (range, loss, delay and their counters): one model for the in-process simulator
# (sim::Radio) and the transport's readers. Eigen and core only, no DDS.
swarmtrack_add_library(NAME radio
  SOURCES src/radio.cc src/hop_schedule.cc
  DEPS swarmtrack::core)
