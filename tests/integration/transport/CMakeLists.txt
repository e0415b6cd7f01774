if(NOT (SWARMTRACK_WITH_DDS AND EXISTS ${PROJECT_SOURCE_DIR}/idl/CMakeLists.txt))
  return()
endif()

# Helper process (echo / discover), also used by benchmarks/dds.
add_executable(swarmtrack_transport_probe probe.cc)
target_link_libraries(swarmtrack_transport_probe PRIVATE swarmtrack::transport Threads::Threads)
swarmtrack_target_defaults(swarmtrack_transport_probe)

# sanitize_dds, sanitize_thread: deploy/test.sh's ASan and TSan stages run these too (the transport
# on both vendors, its threads and the vendors' listener threads).
foreach(t interop discovery)
  set(labels integration)
  if(t STREQUAL "interop")
    list(APPEND labels sanitize_dds sanitize_thread)
  endif()
  swarmtrack_add_test(NAME transport_${t}_test
    SOURCES ${t}_test.cc
    DEPS swarmtrack::transport
    LABELS ${labels} TIMEOUT 180)
  target_compile_definitions(transport_${t}_test PRIVATE
    SWARMTRACK_PROBE_PATH="$<TARGET_FILE:swarmtrack_transport_probe>")
  add_dependencies(transport_${t}_test swarmtrack_transport_probe)
endforeach()

# Reader option ignore_own_participant and >10 instances per keyed topic, every vendor.
swarmtrack_add_test(NAME transport_endpoint_options_test
  SOURCES endpoint_options_test.cc
  DEPS swarmtrack::transport
  LABELS integration sanitize_dds sanitize_thread TIMEOUT 60)

# Discovery modes: a Fast DDS discovery server; multicast SPDP (in a network namespace of its own).
foreach(t discovery_server multicast_discovery)
  swarmtrack_add_test(NAME transport_${t}_test
    SOURCES ${t}_test.cc
    DEPS swarmtrack::transport
    LABELS integration TIMEOUT 120)
endforeach()
