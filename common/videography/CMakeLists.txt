# Shot assignment and viewpoint costs for a team of videography drones (Ray et al., IROS 2021).
# Pure: Eigen, CBC (the ILP), Ceres (the viewpoint MPC) and OMPL (the roadmap between shots), never DDS. GLOBAL so that consumers in other directories resolve
# the imported target carried in this static library's link interface.
find_package(PkgConfig REQUIRED)
find_package(Ceres 2.1 REQUIRED GLOBAL)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET GLOBAL cbc osi-clp)
# OMPL through its CMake config: its pkg-config file forces -std=c++14. The config's variables name
# /usr/include (which must not become a -isystem: it breaks #include_next in libstdc++) and a bare
# "ode" library that is not installed; the library itself pulls in its Boost dependencies.
find_package(ompl 1.5 REQUIRED)
if(NOT TARGET swarmtrack_ompl)
  list(GET OMPL_LIBRARIES 0 _swarmtrack_ompl_lib)
  add_library(swarmtrack_ompl INTERFACE IMPORTED GLOBAL)
  target_include_directories(swarmtrack_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIR})
  target_link_libraries(swarmtrack_ompl INTERFACE ${_swarmtrack_ompl_lib})
endif()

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
    src/roadmap.cc
  DEPS Eigen3::Eigen swarmtrack::core
  PRIVATE_DEPS PkgConfig::CBC Ceres::ceres swarmtrack_ompl)

# The scenario file loader (TOML): a separate target so that the planner keeps its dependencies.
swarmtrack_add_library(NAME videography_scenario
  SOURCES src/scenario.cc
  DEPS swarmtrack::videography
  PRIVATE_DEPS tomlplusplus::tomlplusplus)

# The step classes <-> their messages (protocol/videography_packets.h): the services' codec.
swarmtrack_add_library(NAME videography_wire
  SOURCES src/wire.cc
  DEPS swarmtrack::videography swarmtrack::protocol)
