# A program that is not part of swarmtrack and watches a running swarm: Cyclone DDS's C API and the
# IDL files swarmtrack installs, nothing else of ours. Build it against an installed swarmtrack:
#   cmake -S deploy/examples/watch-swarm -B /tmp/watch -DCMAKE_PREFIX_PATH=<swarmtrack prefix>
# or point it at the IDL directly: -DSWARMTRACK_IDL_DIR=<prefix>/share/swarmtrack/idl
cmake_minimum_required(VERSION 3.16)
project(watch_swarm LANGUAGES C)

find_package(CycloneDDS REQUIRED)
if(NOT SWARMTRACK_IDL_DIR)
  # swarmtrackConfig.cmake says where its IDL files are (swarmtrack_IDL_DIR).
  find_package(swarmtrack CONFIG REQUIRED)
  set(SWARMTRACK_IDL_DIR ${swarmtrack_IDL_DIR})
endif()
if(NOT EXISTS ${SWARMTRACK_IDL_DIR}/swarmtrack/msg/Header.idl)
  message(FATAL_ERROR "SWARMTRACK_IDL_DIR=${SWARMTRACK_IDL_DIR}: no swarmtrack/msg/Header.idl there")
endif()

# The same generation swarmtrack does for itself: every struct is @final on the wire.
idlc_generate(TARGET swarm_types
  FILES ${SWARMTRACK_IDL_DIR}/swarmtrack/msg/Header.idl ${SWARMTRACK_IDL_DIR}/swarmtrack/msg/System.idl
        ${SWARMTRACK_IDL_DIR}/swarmtrack/msg/Estimation.idl
  BASE_DIR ${SWARMTRACK_IDL_DIR}
  INCLUDES ${SWARMTRACK_IDL_DIR}
  DEFAULT_EXTENSIBILITY final)
add_executable(watch_swarm watch_swarm.c)
target_link_libraries(watch_swarm PRIVATE swarm_types CycloneDDS::ddsc m)
