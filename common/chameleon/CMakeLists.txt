# Multi-camera UAV geometry and optimal positioning ("flying chameleons", Vargas et al. 2022).
# GLOBAL so that every consumer directory (tests, benchmarks, services) resolves the imported
# targets that travel in this library's link interface.
find_package(Ceres 2.1 REQUIRED GLOBAL)
find_package(NLopt 2.7 REQUIRED GLOBAL)

swarmtrack_add_library(NAME chameleon
  SOURCES
    src/status.cc
    src/camera.cc
    src/gimbal.cc
    src/geolocation.cc
    src/assignment.cc
    src/positioning.cc
    src/opt_uniform.cc
    src/opt_minmax.cc
    src/brute_force.cc
    src/parse.cc
  DEPS Eigen3::Eigen Ceres::ceres NLopt::nlopt swarmtrack::core)

# Simulated chameleon vehicle (cameras, gimbals, allocation, geolocation, positioning per T_m) and
# its scenario loader: the in-process reference of services/chameleon_{sensing,control}. A separate
# target so that the core library keeps its dependencies.
swarmtrack_add_library(NAME chameleon_vehicle
  SOURCES src/vehicle_model.cc src/wire.cc src/peer_leases.cc
  DEPS swarmtrack::chameleon swarmtrack::core swarmtrack::protocol swarmtrack::target
  PRIVATE_DEPS swarmtrack::scenario_fields tomlplusplus::tomlplusplus)
