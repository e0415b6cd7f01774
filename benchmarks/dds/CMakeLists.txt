# DDS round-trip latency (benchmark a. floor): swarmtrack transport per vendor vs raw ddsperf.
if(NOT TARGET swarmtrack_transport_probe)
  return()  # needs the probe from tests/integration/transport (SWARMTRACK_BUILD_TESTS + DDS)
endif()
add_executable(swarmtrack_dds_latency latency.cc)
target_link_libraries(swarmtrack_dds_latency PRIVATE swarmtrack::transport swarmtrack::report swarmtrack::test_support Threads::Threads)
swarmtrack_target_defaults(swarmtrack_dds_latency)
target_compile_definitions(swarmtrack_dds_latency PRIVATE
  SWARMTRACK_PROBE_PATH="$<TARGET_FILE:swarmtrack_transport_probe>")
add_dependencies(swarmtrack_dds_latency swarmtrack_transport_probe)

# Fast DDS without our transport: the Fast DDS floor of the round-trip table (ddsperf's counterpart).
add_executable(swarmtrack_fastdds_raw fastdds_raw.cc)
target_link_libraries(swarmtrack_fastdds_raw PRIVATE swarmtrack_idl_fastdds)
swarmtrack_target_defaults(swarmtrack_fastdds_raw)
target_compile_definitions(swarmtrack_dds_latency PRIVATE
  SWARMTRACK_FASTDDS_RAW_PATH="$<TARGET_FILE:swarmtrack_fastdds_raw>")
add_dependencies(swarmtrack_dds_latency swarmtrack_fastdds_raw)

# Cyclone without our transport, our Consensus type and QoS: the Cyclone floor beside ddsperf.
add_executable(swarmtrack_cyclone_raw cyclone_raw.cc)
target_link_libraries(swarmtrack_cyclone_raw PRIVATE swarmtrack_idl_cyclone)
swarmtrack_target_defaults(swarmtrack_cyclone_raw)
target_compile_definitions(swarmtrack_dds_latency PRIVATE
  SWARMTRACK_CYCLONE_RAW_PATH="$<TARGET_FILE:swarmtrack_cyclone_raw>")
add_dependencies(swarmtrack_dds_latency swarmtrack_cyclone_raw)
