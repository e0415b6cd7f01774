swarmtrack_add_library(NAME sim
  SOURCES src/radio.cc src/process_steps.cc src/simulation.cc src/metrics.cc src/monte_carlo.cc
  DEPS swarmtrack::scenario swarmtrack::estimation swarmtrack::control swarmtrack::target swarmtrack::sensing
       swarmtrack::protocol swarmtrack::radio Threads::Threads)
