# Fault tests of the distributed run (swarmtrack launch): hostile writer, estimator crash and rejoin,
# radio range in the rendezvous, emulated loss. One binary, one CTest entry per case (each on its own
# DDS domain, so they may run in parallel).
if(NOT TARGET swarmtrack-world OR NOT TARGET swarmtrack)
  return()
endif()

add_executable(swarmtrack_hostile_writer hostile.cc)
target_link_libraries(swarmtrack_hostile_writer PRIVATE swarmtrack::transport)
swarmtrack_target_defaults(swarmtrack_hostile_writer)

add_executable(services_fault_test services_fault_test.cc)
target_link_libraries(services_fault_test PRIVATE swarmtrack::service swarmtrack::report swarmtrack::sim swarmtrack::scenario nlohmann_json::nlohmann_json
  swarmtrack::test_support swarmtrack_test_main GTest::gtest)
swarmtrack_target_defaults(services_fault_test)
set_target_properties(services_fault_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
target_compile_definitions(services_fault_test PRIVATE
  SWARMTRACK_HOSTILE_PATH="$<TARGET_FILE:swarmtrack_hostile_writer>")
add_dependencies(services_fault_test swarmtrack_hostile_writer swarmtrack swarmtrack-world swarmtrack-sensing
  swarmtrack-estimator swarmtrack-control)
# Hostile input into a swarm of each vendor, also under ASan+UBSan (label sanitize_dds: deploy/test.sh):
# the flood into Fast DDS from Cyclone, targeted attacks into Fast DDS and into Cyclone.
set(sanitize_dds_cases HostileWriter AttackConsensusAhead AttackImpersonate)
math(EXPR fault_timeout "90 * ${SWARMTRACK_TEST_TIMEOUT_FACTOR}")
foreach(case HostileWriter AttackStateFarFuture AttackConsensusAhead AttackRestamp AttackStop AttackImpersonate LaunchInterrupted LauncherKilledChildrenStop
    LossyEquivalenceFastDds LossyEquivalenceCycloneDds LossyEquivalenceMixed
    EstimatorCrashAndRejoin LaunchRestartsCrashedEstimator RendezvousRange Loss20Percent RealtimeConverges RealtimeWithRadioDelay)
  add_test(NAME services_fault_${case} COMMAND services_fault_test --gtest_filter=ServicesFault.${case})
  set(labels fault)
  if(case IN_LIST sanitize_dds_cases)
    list(APPEND labels sanitize_dds)
  endif()
  # A case that skips itself (the real-time ones on a host that cannot keep real time) shows as
  # skipped, never passed.
  set_tests_properties(services_fault_${case} PROPERTIES TIMEOUT ${fault_timeout} LABELS "${labels}"
    SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}"
    ENVIRONMENT "SWARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SWARMTRACK_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
endforeach()
# Real time is paced by the wall clock: not alongside other runs on a 2-core host.
set_tests_properties(services_fault_RealtimeConverges services_fault_RealtimeWithRadioDelay PROPERTIES RUN_SERIAL TRUE)

# Bad input refused at the door (scenario files, limits, numbers, the hostile writer's own --help).
add_executable(bad_input_test bad_input_test.cc)
target_link_libraries(bad_input_test PRIVATE swarmtrack::test_support swarmtrack_test_main GTest::gtest)
swarmtrack_target_defaults(bad_input_test)
set_target_properties(bad_input_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
target_compile_definitions(bad_input_test PRIVATE SWARMTRACK_HOSTILE_PATH="$<TARGET_FILE:swarmtrack_hostile_writer>")
add_dependencies(bad_input_test swarmtrack_hostile_writer swarmtrack swarmtrack-estimator)
add_test(NAME services_bad_input COMMAND bad_input_test)
math(EXPR bad_input_timeout "120 * ${SWARMTRACK_TEST_TIMEOUT_FACTOR}")
set_tests_properties(services_bad_input PROPERTIES TIMEOUT ${bad_input_timeout} LABELS "integration;sanitize_dds"
  SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}"
  ENVIRONMENT "SWARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SWARMTRACK_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
