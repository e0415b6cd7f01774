# Network fault tests (label `network`): `swarmtrack netlab` puts the world and every vehicle in its
# own network namespace and faults are applied by the kernel (nftables). They need root
# (CAP_NET_ADMIN); without it every case skips (GTEST_SKIP; CTest shows it skipped, never passed).
# One CTest entry per case; each runs in namespaces of its own (unique prefix per run) on its own
# DDS domain, so they may run in parallel.
if(NOT TARGET swarmtrack OR NOT TARGET swarmtrack-world)
  return()
endif()
add_executable(network_fault_test network_fault_test.cc)
target_link_libraries(network_fault_test PRIVATE swarmtrack::report nlohmann_json::nlohmann_json swarmtrack::test_support swarmtrack_test_main GTest::gtest)
swarmtrack_target_defaults(network_fault_test)
set_target_properties(network_fault_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_dependencies(network_fault_test swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control swarmtrack-discovery)
set(network_env "SWARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SWARMTRACK_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
foreach(case RadioRangeInNetwork BurstCutOneway PartitionHeal ProcessFaults LateJoin MulticastAndServer)
  add_test(NAME network_${case} COMMAND network_fault_test --gtest_filter=Network.${case})
  set_tests_properties(network_${case} PROPERTIES TIMEOUT 240 LABELS network ENVIRONMENT "${network_env}"
    SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}")
endforeach()
# Random loss 10 / 30 / 50 %: reliable repair at every lockstep hop makes these runs minutes long
# on 2 cores (10 %: 3 min), so they carry the label `loss_sweep` instead of `network` (ctest -L loss_sweep).
foreach(case LossSweepLow LossSweepHigh)
  add_test(NAME network_${case} COMMAND network_fault_test --gtest_filter=Network.${case})
  set_tests_properties(network_${case} PROPERTIES TIMEOUT 1800 LABELS loss_sweep ENVIRONMENT "${network_env}"
    SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}")
endforeach()
# The memory of each process over a 10-minute (simulated) run: 2 min of wall time on 2 cores.
add_test(NAME network_MemoryTenMinutes COMMAND network_fault_test --gtest_filter=Network.MemoryTenMinutes)
set_tests_properties(network_MemoryTenMinutes PROPERTIES TIMEOUT 900 LABELS network ENVIRONMENT "${network_env}"
  SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}")
# Host commands (swarmtrack world / vehicle, supervised) on this host's loopback: no root needed.
add_test(NAME services_host_commands COMMAND network_fault_test --gtest_filter=HostCommands.*)
set_tests_properties(services_host_commands PROPERTIES TIMEOUT 180 LABELS integration ENVIRONMENT "${network_env}"
  SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}")
# The compose file `swarmtrack compose` prints, validated by `docker-compose config` (skipped without it).
add_test(NAME compose_config COMMAND network_fault_test --gtest_filter=Compose.*)
set_tests_properties(compose_config PROPERTIES TIMEOUT 60 LABELS integration ENVIRONMENT "${network_env}"
  SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}")
