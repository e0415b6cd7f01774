# DDS round-trip latency (benchmark a. floor): swarmtrack transport per vendor vs raw ddsperf.
if(NOT TARGET swarmtrack_transport_probe)
  return()  # needs the probe from tests/integration/transport (SWARMTRACK_BUILD_TESTS + DDS)
endif()
add_executable(swarmtrack_dds_latency latency.cc)
target_link_libraries(swarmtrack_dds_latency PRIVATE swarmtrack::transport Threads::Threads)
swarmtrack_target_defaults(swarmtrack_dds_latency)
target_compile_definitions(swarmtrack_dds_latency PRIVATE
  SWARMTRACK_PROBE_PATH="$<TARGET_FILE:swarmtrack_transport_probe>")
add_dependencies(swarmtrack_dds_latency swarmtrack_transport_probe)
