# Shot assignment and viewpoint costs for a team of videography drones (Ray et al., IROS 2021).
# Pure: Eigen, CBC (the ILP) and Ceres (the viewpoint MPC), never DDS. GLOBAL so that consumers in other directories resolve
# the imported target carried in this static library's link interface.
find_package(PkgConfig REQUIRED)
find_package(Ceres 2.1 REQUIRED GLOBAL)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET GLOBAL cbc osi-clp)

swarmtrack_add_library(NAME videography
  SOURCES
    src/ellipsoid.cc
    src/shot.cc
    src/target_model.cc
    src/heuristic.cc
    src/assignment.cc
    src/planner.cc
    src/mpc.cc
    src/flight.cc
    src/flight_steps.cc
  DEPS Eigen3::Eigen swarmtrack::core
  PRIVATE_DEPS PkgConfig::CBC Ceres::ceres)

# The scenario file loader (TOML): a separate target so that the planner keeps its dependencies.
swarmtrack_add_library(NAME videography_scenario
  SOURCES src/scenario.cc
  DEPS swarmtrack::videography
  PRIVATE_DEPS tomlplusplus::tomlplusplus)

# The step classes <-> their messages (protocol/videography_packets.h): the services' codec.
swarmtrack_add_library(NAME videography_wire
  SOURCES src/wire.cc
  DEPS swarmtrack::videography swarmtrack::protocol)
