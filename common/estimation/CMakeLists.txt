swarmtrack_add_library(NAME estimation
  SOURCES src/centre_measurement.cc src/consensus.cc src/consensus_kalman_filter.cc src/consensus_rounds.cc
          src/vehicle_estimator.cc
  DEPS swarmtrack::core swarmtrack::protocol swarmtrack::sensing)
